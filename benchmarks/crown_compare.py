"""Gauge peaks and energy budget of explosion-crown-2d runs side by side.

    sphkit simulate explosion-crown-2d --set phases.charge.h=fixed --out runs/crown-fixed
    python benchmarks/crown_compare.py runs/crown-fixed runs/crown-adaptive ...

Per run: each gauge's peak pressure and its time (sphkit.validation.crown.gauge_peaks),
the drift of the total energy at the end and its largest excursion, the gas's internal
and the kinetic energy over the initial total (sphkit.validation.energy.budget).
"""
from __future__ import annotations

import sys
import tomllib

import numpy as np

from sphkit.io import open_run
from sphkit.scene import scene_from_dict
from sphkit.validation.crown import gauge_peaks
from sphkit.validation.energy import budget


def main(argv=None) -> int:
    paths = sys.argv[1:] if argv is None else argv
    if not paths:
        print(__doc__, file=sys.stderr)
        return 2
    for path in paths:
        with open_run(path) as run:
            scene = scene_from_dict(tomllib.loads(run.scene_text), source=path)
        b = budget(path, scene)
        gas = scene.phases[0].name
        print(f"{path}: t = {b['time'][-1] * 1e6:.1f} us")
        for name, v in gauge_peaks(path).items():
            print(f"  {name}: {v['peak'] / 1e9:.3f} GPa at {v['t_peak'] * 1e6:.2f} us")
        e0 = b["total"][0]
        print(f"  energy drift {100 * b['drift'][-1]:+.2f} % (largest {100 * np.max(np.abs(b['drift'])):.1f} %), "
              f"{gas} internal {b[f'stored:{gas}'][-1] / e0:.3f} E0, kinetic {b['kinetic'][-1] / e0:.3f} E0")
    return 0


if __name__ == "__main__":
    sys.exit(main())
