"""A charge inside a water ring, expanding into vacuum (explosion-crown-2d without its
box and gauges): the gas's internal energy against the adiabat of the cavity it fills,
for each scheme of the gas's smoothing length.

The cavity radius r_c is the mean distance to the centre of the innermost water layer
(the water particles within dx of the smallest radius); a uniform isentropic gas filling
it has E_ad = E_gas(0) (r_c(0) / r_c)^(2 (gamma - 1)). Artificial viscosity heats the gas,
so E_gas >= E_ad is expected, with the excess the shock heating of its first reverberations.

    PYTHONPATH=$PWD NUMBA_NUM_THREADS=1 python benchmarks/charge_ring_vacuum.py \
        [--modes fixed,adaptive,grad-h] [--t-end 1e-4] [--set KEY=VALUE ...]
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from sphkit.scene import scene_from_dict
from sphkit.scene.source import apply_overrides, read_scene_file, resolve_scene
from sphkit.solver import Simulation


def ring_scene(mode: str, sets=()):
    """The crown scene without walls and gauges, the charge's h = ``mode``."""
    path = resolve_scene("explosion-crown-2d")
    raw = read_scene_file(path)
    raw.pop("walls", None)
    raw.pop("gauges", None)
    raw = apply_overrides(raw, [f"phases.charge.h={mode}", *sets], str(path))
    return scene_from_dict(raw, source=str(path), base_dir=str(path.parent))


def cavity_radius(sim) -> float:
    n, F = sim.n_fluid, sim.F
    water = F.phase[:n] == 1
    r = np.linalg.norm(F.x[:n][water], axis=1)
    return float(np.mean(r[r < r.min() + sim.scene.dx]))


def run(mode: str, t_end: float, samples: int, sets=()):
    sim = Simulation(ring_scene(mode, sets))
    n, F = sim.n_fluid, sim.F
    gas = F.phase[:n] == 0
    gamma = sim.scene.phases[0].eos.gamma

    def energies():
        kin = 0.5 * F.m[:n] * np.einsum("ij,ij->i", F.v[:n], F.v[:n])
        return float(np.sum(F.m[:n][gas] * F.e[:n][gas])), float(kin.sum())

    e_gas0, _ = energies()
    r0 = cavity_radius(sim)
    rows, t0 = [], time.perf_counter()
    for t_mark in np.linspace(t_end / samples, t_end, samples):
        while sim.t < t_mark * (1 - 1e-12):
            sim.step(dt_max=t_mark - sim.t)
        sim.check()
        e_gas, kin = energies()
        rc = cavity_radius(sim)
        rows.append((sim.t, e_gas / e_gas0, (r0 / rc) ** (2 * (gamma - 1)), rc, kin / e_gas0))
    return rows, sim.step_count, time.perf_counter() - t0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--modes", default="fixed,adaptive,grad-h")
    ap.add_argument("--t-end", type=float, default=1e-4)
    ap.add_argument("--samples", type=int, default=5)
    ap.add_argument("--set", action="append", default=[], help="scene override key=value")
    a = ap.parse_args(argv)
    print("| gas h | t [us] | E_gas / E_gas(0) | adiabat of the cavity | cavity radius [m] "
          "| kinetic / E_gas(0) |")
    print("|---|---|---|---|---|---|")
    for mode in a.modes.split(","):
        rows, steps, secs = run(mode, a.t_end, a.samples, a.set)
        for t, e, ad, rc, kin in rows:
            print(f"| {mode} | {t * 1e6:.0f} | {e:.3f} | {ad:.3f} | {rc:.4f} | {kin:.3f} |")
        print(f"| {mode}: {steps} steps, {secs:.0f} s stepping | | | | | |", flush=True)


if __name__ == "__main__":
    main()
