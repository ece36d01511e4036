# %% [markdown]
# # Tutorial 5: sediment flushing, built step by step
#
# The paper's first application (sec. 3 and 5.1): a reservoir with a saturated sand bed
# 0.165 m thick under water 0.8 m deep is drained through a bottom outlet at q0 = 7.9e-3
# m3/s (per metre of width); the outflow scours the bed in front of the intake. The SPH
# model needs four ingredients beyond the water solver of tutorials 1-3:
#
# 1. **grain states** — every sediment particle is *hidden* (under other grains: part of
#    the boundary, fixed, carrying the lithostatic pressure of the paper's eq. 13),
#    *exposed* (at the water-sediment interface) or *eroded* (a very viscous fluid,
#    750 Pa s, moving through the same balance equations as the water);
# 2. an **erosion criterion** for exposed grains: the Shields criterion with the bed shear
#    stress from the log law and a critical Shields parameter corrected for the bed slope;
# 3. the **interface** found in columns of side 2h (the highest bed grain, the lowest
#    fluid particle above it);
# 4. an **outlet** that drains at the prescribed discharge.
#
# This script shows each model with numbers, builds the scene as a table (it is the
# built-in `flushing-2d` when DX = 0.01 m), runs it and plots the eroded bed.
#
#     python tutorials/05_sediment_flushing.py
#
# `SPHKIT_TUTORIAL_DX` (default 0.02 m) and `SPHKIT_TUTORIAL_TEND` (default 1 s) set the
# resolution and the simulated time; output goes to `tutorials/output/` (or to
# `SPHKIT_TUTORIAL_OUT`). The full case (dx = 0.01 m to 11 s) is
# `sphkit simulate flushing-2d`, about 7 minutes on one core (4.4 on two); its results are in
# `benchmarks/results/FLUSHING.md`.

# %%
import math
import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from sphkit.erosion import (CRITICAL_SHIELDS, SedimentProperties, Shields,  # noqa: E402
                            critical_shear_stress, critical_shields_parameter,
                            friction_velocity, lithostatic_pressure, slope_factor)
from sphkit.plan import assemble  # noqa: E402
from sphkit.runner import run_scene  # noqa: E402
from sphkit.scene import scene_from_dict  # noqa: E402
from sphkit.validation.flushing import (bed_profile, mass_balance_error,  # noqa: E402
                                        outlet_history, water_surface)

DX = float(os.environ.get("SPHKIT_TUTORIAL_DX", "0.02"))
T_END = float(os.environ.get("SPHKIT_TUTORIAL_TEND", "1.0"))
OUT = Path(os.environ.get("SPHKIT_TUTORIAL_OUT", Path(__file__).parent / "output"))
OUT.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## 1. The sediment: paper Table 1
#
# `SedimentProperties` holds the grain and water data in one place. The paper gives the
# *saturated* bed density (1750 kg/m3) and the porosity (0.53); the grain density follows
# from rho_sat = n rho_w + (1 - n) rho_grain:

# %%
sand = SedimentProperties()
print(sand)
print(f"grain density {sand.rho_grain:.1f} kg/m3, s = {sand.s:.3f}, D* = {sand.d_star:.3f}, "
      f"k_s = {sand.ks * 1e3:.2f} mm")

# %% [markdown]
# ## 2. When does a grain move? The Shields criterion
#
# A grain at the interface is eroded when the bed shear stress exceeds the critical one:
#
#     tau_b = rho_w u*^2  >  tau_c = k theta_cr (rho_grain - rho_w) g d50
#
# *The critical Shields parameter* theta_cr comes from a threshold curve. The paper's
# authors fit it in the grain Reynolds number Re* = u* d50 / nu (curve "manenti"); the
# curves of Soulsby & Whitehouse, Brownlie and van Rijn depend on the grain alone
# through D*. For our grain (D* = 2.5) they differ by a factor of 1.3. (The authors' fit
# is discontinuous at Re* = 1, 0.100 -> 0.113, and at Re* = 500, as published.)

# %%
for curve in CRITICAL_SHIELDS:
    arg = {"re_star": 1.0} if curve == "manenti" else {"d_star": sand.d_star}
    th = critical_shields_parameter(curve, **arg)
    tau = critical_shear_stress(th, rho_grain=sand.rho_grain, rho_fluid=sand.rho_w, d50=sand.d50)
    print(f"{curve:>20}: theta_cr = {th:.4f}, tau_c = {tau:.4f} Pa")

# %% [markdown]
# *The friction velocity* u* is not known in SPH: the model reads the speed U of the
# fluid particle just above the grain, at distance z, and inverts the log law
# U / u* = ln(z / z0) / kappa, with a roughness length z0 that depends on u* itself
# (smooth, rough or transitional: 0.11 nu/u* + k_s/30), by fixed-point iteration. The
# speed at which a grain starts to move is then a property of the model:

# %%
model = Shields(properties=sand)
z = 0.5 * 0.01                     # a partner particle half a spacing above the grain
u_c = model.critical_speed(z)
u_star = friction_velocity(u_c, z, nu=sand.nu_w, ks=sand.ks)
print(f"onset: U = {u_c:.4f} m/s at z = {z * 1e3:.0f} mm -> u* = {u_star * 1e3:.2f} mm/s, "
      f"tau_b = {sand.rho_w * u_star**2:.4f} Pa")

# %% [markdown]
# *Slopes* change the threshold: a grain on a bed sloping down in the flow direction
# moves more easily (k < 1), uphill less easily (k > 1); at the angle of repose (30
# degrees here) a downhill grain moves with no flow at all (Seminara et al. 2002):

# %%
betas = np.radians(np.linspace(-25, 29, 60))
ks = [slope_factor(b, 0.0, phi=sand.phi) for b in betas]
print(f"k at 10 deg downhill {slope_factor(math.radians(10), phi=sand.phi):.3f}, "
      f"10 deg uphill {slope_factor(math.radians(-10), phi=sand.phi):.3f}")

fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 3.8))
re = np.logspace(-1, 3, 200)
a1.semilogx(re, [critical_shields_parameter("manenti", re_star=r) for r in re], label="manenti (Re*)")
for curve in ("soulsby-whitehouse", "brownlie", "van-rijn"):
    a1.axhline(critical_shields_parameter(curve, d_star=sand.d_star), ls="--", lw=1,
               label=f"{curve} (D* = {sand.d_star:.2f})", color=f"C{list(CRITICAL_SHIELDS).index(curve)}")
a1.set_xlabel("Re* = u* d50 / nu")
a1.set_ylabel("theta_cr")
a1.legend(fontsize=7)
a1.set_title("critical Shields parameter")
a2.plot(np.degrees(betas), ks)
a2.set_xlabel("bed slope beta [deg] (> 0: flow downhill)")
a2.set_ylabel("k")
a2.set_title("slope factor of the critical shear")
fig.tight_layout()
fig.savefig(OUT / "shields_curves.png", dpi=110)
plt.close(fig)

# %% [markdown]
# ## 3. Hidden grains carry the lithostatic pressure (paper eq. 13)
#
# A hidden grain is part of the boundary: it does not move and its density is not
# integrated; its pressure is the weight of the water and of the saturated sediment above
# it. Under 0.64 m of water, at the bottom of the 0.16 m bed:

# %%
p_bottom = lithostatic_pressure(h_w=0.64, depth=0.16)
print(f"p = {p_bottom:.0f} Pa (water alone: {1000 * 9.80665 * 0.64:.0f} Pa)")

# %% [markdown]
# ## 4. The scene, key by key
#
# The tank of the paper's Fig. 4 is not in its text; we reconstruct it from the
# particle count (about 3300 at dx = 0.01 m): a reservoir 0.41 m long. The reasoning is
# in `data/scenes/flushing-2d.toml`. The walls are semi-analytic (the paper's), one
# polyline with a gap in the right wall (0.10 <= z <= 0.20 m): the outlet.
#
# The outlet drains at the prescribed discharge. Past the opening, a **buffer** (here
# 3 dx long, longer than the kernel support) slides out as a plug at
# u_b = q0 L_b / V_b, where V_b is the volume of water in it, corrected so that the
# drained volume follows q0 t; particles beyond the buffer are drained and counted.
# At the start the buffer holds water above the bed level and bed grains below it (the
# bed runs on into the outlet channel): an empty buffer would leave the bed face at the
# opening standing against a void.
#
# An eroded grain is a fluid of 750 Pa s: with an explicit viscous term it would limit the
# step to 0.125 h^2 rho / mu (4.6e-5 s at dx = 0.01 m, against ~1e-4 s from the sound
# speed). `viscous_update = "implicit"` takes the viscosity among sediment particles and
# against the walls out of the rates and applies it after each velocity update as a
# backward Euler step (`sphkit.implicit`: a small symmetric system over the moving
# grains, solved by conjugate gradients). Backward Euler damps a stiff mode in one step
# instead of amplifying it, so the sound speed sets the step again. The water-sediment
# pairs stay explicit (their harmonic-mean viscosity is below twice the water's).
# With that, `pec` (one rate evaluation per step) is the cheapest stable scheme here.

# %%
def flushing_scene(dx=DX, t_end=T_END):
    buffer = 3 * dx
    water = {"kind": "liquid",
             "eos": {"law": "linear", "rho0": 1000.0, "eps": 1.0e6},   # c = 31.6 m/s
             "viscosity": 1.0e-3, "artificial_viscosity": {"alpha": 0.2, "beta": 0.0},
             "pressure_smoothing": 0.2, "initial": "hydrostatic",
             "regions": [{"shape": "box", "lower": [0.0, 0.16], "upper": [0.41, 0.8]},
                         {"shape": "box", "lower": [0.41, 0.16], "upper": [0.41 + buffer, 0.2]}]}
    sediment = {"kind": "sediment",
                "eos": {"law": "linear", "rho0": 1750.0, "eps": 1.75e6},
                "viscosity": 750.0,                                  # eroded state [Pa s]
                "viscous_update": "implicit",                        # see below
                "artificial_viscosity": {"alpha": 0.2, "beta": 0.0}, "pressure_smoothing": 0.2,
                "regions": [{"shape": "box", "lower": [0.0, 0.0], "upper": [0.41, 0.165]},
                            {"shape": "box", "lower": [0.41, 0.10], "upper": [0.41 + buffer, 0.165]}],
                "erosion": {"model": "shields", "curve": "manenti", "d50": 1.0e-4,
                            "porosity": 0.53, "roughness_factor": 3.0, "angle_of_repose_deg": 30.0}}
    return {
        "name": "flushing-tutorial", "dimension": 2,
        "domain": {"lower": [-0.1, -0.1], "upper": [0.8, 1.1]},
        "numerics": {"dx": dx, "h_over_dx": 1.25, "kernel": "wendland-c2",
                     "integrator": "pec", "cfl": 0.25, "t_end": t_end},
        "gravity": {"g": [0.0, -9.81]},
        "output": {"dt": t_end / 4},
        "phases": {"water": water, "sediment": sediment},
        # the opening is a hole through the wall, twice the buffer long (its floor and
        # ceiling are walls); the outlet box is the hole's section (flushing-2d)
        "walls": {"model": "semi-analytic",
                  "polyline": [[0.41 + 2 * buffer, 0.20], [0.41, 0.20], [0.41, 1.0], [0.0, 1.0],
                               [0.0, 0.0], [0.41, 0.0], [0.41, 0.10], [0.41 + 2 * buffer, 0.10]]},
        "outlets": [{"name": "bottom-outlet", "lower": [0.41, 0.10], "upper": [0.8, 0.20],
                     "discharge": 7.9e-3, "direction": [1.0, 0.0], "buffer": buffer}],
    }


scene = scene_from_dict(flushing_scene())
plan = assemble(scene)
print(plan)

# %% [markdown]
# The plan lists what each rate evaluation does, in order: the equation of state, the
# Shields test (first, so that the rows that move are known before anything is computed
# for them), the wall integrals (held grains need none: they are skipped), the pressure
# smoothing of the paper's eq. 7 in its wall-aware form (tutorial 3), the interface
# columns and the lithostatic bed pressure (after the smoothing, which must not touch
# it), the balance equations with the interface form of the pressure gradient between
# water and sediment (summed over the moving particles only), the wall terms, gravity,
# and the holds (bed grains and drained particles keep zero rates).
#
# ## 5. Run it

# %%
out = OUT / "flushing"
summary = run_scene(scene, out, overwrite=True)
# With the implicit viscous update the sound speed limits the step, also once grains are
# eroded.
print(f"{summary.steps} steps to t = {summary.t:.3g} s in {summary.wall_seconds:.1f} s; "
      f"dt limited mostly by {summary.dt_limit}")

hist = outlet_history(out / "run.vtkhdf", "bottom-outlet")
print(f"drained {hist['volume'][-1]:.4g} m2 per metre against q0 t = {7.9e-3 * summary.t:.4g}; "
      f"mass balance error {mass_balance_error(hist):.1e}")

# %% [markdown]
# ## 6. The eroded bed
#
# The run file keeps the bed profile (the highest bed grain of each column) at every
# frame, and the grain states as the point field `state` (-1 fluid, 0 hidden, 1 exposed,
# 2 eroded, 3 drained), which the viewer colours (`sphkit view`).

# %%
from sphkit.io import open_run  # noqa: E402

with open_run(out / "run.vtkhdf") as run:
    last = run.frame(run.n_frames - 1)
    t_last = run.times[-1]
fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
for t in (0.0, t_last):
    a1.step(*bed_profile(out / "run.vtkhdf", t), where="mid", label=f"bed, t = {t:.2g} s")
xs, zs = water_surface(last, width=2.5 * DX)
a1.plot(xs[xs < 0.41], zs[xs < 0.41], ":", label=f"water surface, t = {t_last:.2g} s")
a1.set_xlabel("x [m]")
a1.set_ylabel("z [m]")
a1.legend(fontsize=8)
keep = last["state"] != 3
sc = a2.scatter(last["points"][keep, 0], last["points"][keep, 1], c=last["state"][keep], s=6,
                cmap="viridis", vmin=-1, vmax=2)
fig.colorbar(sc, ax=a2, label="state (-1 fluid, 0 hidden, 1 exposed, 2 eroded)")
a2.set_aspect("equal")
a2.set_title(f"grain states at t = {t_last:.2g} s")
fig.tight_layout()
fig.savefig(OUT / "flushing_profile.png", dpi=110)
plt.close(fig)
print("figures:", sorted(p.name for p in OUT.glob("*.png")))
