"""Source lines of the pair kernel in the generated gather loops (sphkit.loops.fused).

A pair term names the kernel values its body takes (:attr:`sphkit.terms.base.Term.kernel`):
the symmetric ``w``, ``dw`` (one h, or the kernel average with per-particle h), and with
per-particle h the one-sided ``w_i``, ``dw_i``, ``w_j``, ``dw_j`` and ``dwdh_i``. A stage
whose terms take only ``w`` and ``dw`` gets the lines it had before the one-sided values
existed, character for character.
"""
from __future__ import annotations


def kernel_fixed(f_alias, df_alias, I3):
    """w, dw of the pair with the plan's one h: q = r / h, w = sigma_D/h^D W(q),
    dw = sigma_D/h^(D+1) W'(q) (inv_h, wfac, dwfac are arguments of the loop)."""
    return [f"{I3}q = r * inv_h",
            f"{I3}w = wfac * {f_alias}(q) if live else 0.0",
            f"{I3}dw = dwfac * {df_alias}(q) if live else 0.0"]


def powers(name, dim):
    return " * ".join([name] * dim)


def kernel_adaptive(f_alias, df_alias, dim, I2, I3):
    """(row lines, pair lines) of the kernel-averaged pair kernel with per-particle h
    (Hernquist & Katz 1989): W_ij = (W(r, h_i) + W(r, h_j))/2 and its r-derivative, h from
    field ``h``; ``wfac`` is sigma_D here (the factors are made per particle)."""
    row = [f"{I2}h_i = F_h[i]", f"{I2}ih_i = 1.0 / h_i", f"{I2}wf_i = wfac * {powers('ih_i', dim)}",
           f"{I2}dwf_i = wf_i * ih_i"]
    pair = [f"{I3}h_j = F_h[j]", f"{I3}ih_j = 1.0 / h_j", f"{I3}wf_j = wfac * {powers('ih_j', dim)}",
            f"{I3}q = r * ih_i", f"{I3}qj = r * ih_j",
            f"{I3}w = 0.5 * (wf_i * {f_alias}(q) + wf_j * {f_alias}(qj)) if live else 0.0",
            f"{I3}dw = 0.5 * (dwf_i * {df_alias}(q) + wf_j * ih_j * {df_alias}(qj)) if live else 0.0"]
    return row, pair


KERNEL_VALUES = ("w", "dw", "w_i", "dw_i", "w_j", "dw_j", "dwdh_i")   # what a pair term may take


def kernel_one_sided(f_alias, df_alias, dim, adaptive, I3):
    """Pair lines of the one-sided kernel values (after the symmetric ``w``, ``dw`` lines'
    inputs): w_i = W(r, h_i), dw_i = dW(r, h_i)/dr, w_j, dw_j likewise with h_j, and
    dW(r, h_i)/dh_i = -(D w_i + r dw_i) / h_i (from W = sigma_D h^-D f(r/h)); the
    symmetric w, dw are then their averages (the same kernel average, Hernquist & Katz
    1989). With one h every value is the pair's w or dw."""
    if not adaptive:
        return [f"{I3}q = r * inv_h",
                f"{I3}w = wfac * {f_alias}(q) if live else 0.0",
                f"{I3}dw = dwfac * {df_alias}(q) if live else 0.0",
                f"{I3}w_i = w", f"{I3}w_j = w", f"{I3}dw_i = dw", f"{I3}dw_j = dw",
                f"{I3}dwdh_i = -({dim}.0 * w + r * dw) * inv_h"]
    return [f"{I3}h_j = F_h[j]", f"{I3}ih_j = 1.0 / h_j", f"{I3}wf_j = wfac * {powers('ih_j', dim)}",
            f"{I3}q = r * ih_i", f"{I3}qj = r * ih_j",
            f"{I3}w_i = wf_i * {f_alias}(q) if live else 0.0",
            f"{I3}dw_i = dwf_i * {df_alias}(q) if live else 0.0",
            f"{I3}w_j = wf_j * {f_alias}(qj) if live else 0.0",
            f"{I3}dw_j = wf_j * ih_j * {df_alias}(qj) if live else 0.0",
            f"{I3}w = 0.5 * (w_i + w_j)", f"{I3}dw = 0.5 * (dw_i + dw_j)",
            f"{I3}dwdh_i = -({dim}.0 * w_i + r * dw_i) * ih_i"]
