# %% [markdown]
# # Tutorial 4: from Sod's shock tube to an underwater charge
#
# The explosion solver of the paper (its sections 4 and 5.2) in three steps of growing
# difficulty, each checked against something we trust:
#
# 1. **Sod's shock tube** (1D): an ideal gas with the energy equation, Monaghan artificial
#    viscosity and the symplectic integrator, against the exact Riemann solution written in
#    the project (`sphkit.validation.riemann`).
# 2. **A detonated charge expanding into vacuum** (2D): the front speed against the
#    centred-rarefaction value 2 c0 / (gamma - 1), and the total energy (conserved).
# 3. **The charge inside a water ring in a rigid box** (2D, semi-analytic walls): the shock
#    reaches the walls and reflects; the gauges record GPa pressures.
#
#     python tutorials/04_sod_to_underwater_charge.py
#
# `SPHKIT_TUTORIAL_DX` scales the resolutions (default 1: the sizes below; the tests run it
# coarser) and output goes to `tutorials/output/` (or `SPHKIT_TUTORIAL_OUT`).

# %%
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sphkit.io import open_run  # noqa: E402
from sphkit.plan import assemble  # noqa: E402
from sphkit.plots import plot_gauges  # noqa: E402
from sphkit.runner import run_scene  # noqa: E402
from sphkit.scene import load_scene  # noqa: E402
from sphkit.validation import riemann, sod, vacuum  # noqa: E402
from sphkit.validation.crown import energy_history, gauge_peaks  # noqa: E402

# The tests set SPHKIT_TUTORIAL_DX = 0.05 (a coarse run); read it as "coarser by 0.05/0.02".
COARSE = float(os.environ.get("SPHKIT_TUTORIAL_DX", "0.02")) / 0.02
OUT = Path(os.environ.get("SPHKIT_TUTORIAL_OUT", Path(__file__).parent / "output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## 1. Sod's shock tube
#
# Left state (rho, u, p) = (1, 0, 1), right (0.125, 0, 0.1), gamma = 1.4, diaphragm at
# x = 0.5, t = 0.2. The plan shows what a gas phase brings in: the energy equation (paper
# eq. 14), the ideal-gas law (eq. 15), and across the contact the volume form of the
# continuity equation.

# %%
dx = 0.0025 * COARSE
scene = load_scene("sod-1d", [f"numerics.dx={dx}"])
print(assemble(scene))
summary = run_scene(scene, OUT / "sod", overwrite=True)
with open_run(summary.path) as run:
    frame = run.frame(-1)
    t = float(run.times[-1])
err = sod.l1_errors(frame, t)
print(f"Sod at dx = {dx:g}: L1 rho {err['rho']:.4f}, u {err['u']:.4f}, p {err['p']:.4f} "
      f"({summary.steps} steps)")

x = np.linspace(0.0, 1.0, 800)
rho_e, u_e, p_e = riemann.sample(sod.LEFT, sod.RIGHT, sod.GAMMA, x, t, sod.X0)
xs = frame["points"][:, 0]
keep = (xs >= 0) & (xs <= 1)
fig, axes = plt.subplots(1, 3, figsize=(11, 3.2))
for ax, q, exact, name in zip(axes, ("density", None, "pressure"), (rho_e, u_e, p_e), ("rho", "u", "p")):
    values = frame["velocity"][:, 0] if q is None else frame[q]
    ax.plot(x, exact, "k-", lw=1, label="exact")
    ax.plot(xs[keep], values[keep], ".", ms=2, label="sphkit")
    ax.set_title(name)
axes[0].legend()
fig.tight_layout()
fig.savefig(OUT / "sod.png", dpi=110)

# %% [markdown]
# The errors are first order in dx (the measured ladder is in the README and in
# `docs/accuracy.md`); the shock is spread over a few h by the artificial viscosity.
#
# ## 2. The charge in vacuum
#
# TNT-like gas at rho0 = 1630 kg/m3 with e0 = 4.29 MJ/kg, fully detonated at t = 0, 20 x 60
# particles on a polar layout (paper Table 2). Into vacuum the continuum front runs at
# 2 c0 / (gamma - 1); SPH particles carry finite mass to the front and lag it.

# %%
scene = load_scene("explosion-vacuum-2d", [f"output.dt={2e-5}"])
summary = run_scene(scene, OUT / "vacuum", t_end=6e-5 / COARSE, overwrite=True)
with open_run(summary.path) as run:
    times, radii, energies = [], [], []
    for k in range(run.n_frames):
        f = run.frame(k)
        times.append(run.times[k])
        radii.append(float(np.linalg.norm(f["points"][:, :2], axis=1).max()))
        energies.append(vacuum.total_energy(f))
gas = scene.phases[0].eos
u_ref = vacuum.front_speed_reference(gas.gamma, gas.rho0, gas.e0)
print(f"vacuum: outer particle at {radii[-1]:.4f} m after {times[-1] * 1e6:.0f} us; "
      f"front speed {vacuum.front_speed(times, radii):.0f} m/s vs 2 c0/(gamma-1) = {u_ref:.0f} m/s; "
      f"energy drift {energies[-1] / energies[0] - 1:+.2e}")

# %% [markdown]
# The energy is conserved to a few 1e-5 (the symplectic integrator and the symmetric
# energy equation), while the outermost particle runs at about a quarter of the
# continuum front speed: the last particle is a finite mass pushed by a pressure that
# falls to zero, and a particle method cannot represent the vanishing density of the
# rarefaction tail (the paper describes this behaviour at the edge after ~40 us).
#
# ## 3. The charge in a water ring inside a rigid box
#
# Now a second phase: water (Tait law, gamma_W = 7, c0 = 1500 m/s) from r = 0.05 to 0.12 m
# around the charge, in a rigid 0.30 m box with semi-analytic walls, and four gauges. The
# gas pushes the ring out at ~500 m/s; the shock in the water reaches the walls first.

# %%
scene = load_scene("explosion-crown-2d", [f"numerics.dx={0.005 * COARSE}"])
summary = run_scene(scene, OUT / "crown", overwrite=True)
peaks = plot_gauges(summary.path, OUT / "crown_gauges.png")
for name, v in gauge_peaks(summary.path).items():
    print(f"{name:16s} peak {v['peak'] / 1e9:6.3f} GPa at {v['t_peak'] * 1e3:.4f} ms")
hist = energy_history(summary.path, water_phase=1, water_eos=scene.phase("water").eos)
print(f"mechanical energy at 0.2 ms: {hist['total'][-1] / hist['total'][0]:.2f} of the initial")
with open_run(summary.path) as run:
    f = run.frame(run.n_frames // 2)
    tmid = run.times[run.n_frames // 2]
fig, ax = plt.subplots(figsize=(5, 5))
sc = ax.scatter(f["points"][:, 0], f["points"][:, 1], c=f["pressure"] / 1e9, s=4, cmap="inferno")
ax.plot([-0.15, 0.15, 0.15, -0.15, -0.15], [-0.15, -0.15, 0.15, 0.15, -0.15], "k-")
fig.colorbar(sc, label="pressure [GPa]")
ax.set_aspect("equal")
ax.set_title(f"t = {tmid * 1e3:.3f} ms")
fig.savefig(OUT / "crown_pressure.png", dpi=110)

# %% [markdown]
# What to take away: the wall gauge sees the reflected shock at GPa level (3.1 GPa at
# 0.086 ms at dx = 0.005 m; the paper reports about 1 GPa at about 0.07 ms), and the run
# stays inside the box. The mechanical energy falls by about 30 %: the liquid's
# artificial viscosity (alpha 0.2, beta 10) and XSPH remove it and the liquid phase has no
# energy equation to store it as heat. The softer gamma_W = 1.4 water (try
# `--set phases.water.eos.gamma=1.4`) gives the lower, later peak, 1.7 GPa at 0.097 ms;
# it used to go through the wall at ~0.07 ms until the walls got the quadratic (beta) part
# of the artificial viscosity (issue 4, sphkit/boundaries/sa_beta.py).
