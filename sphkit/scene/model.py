"""Scene dataclasses. Plain data: what exists, with units, and nothing numerical."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True, kw_only=True)
class Region:
    """Initial particle geometry of a phase.

    shape "box": lower, upper [m]; "circle": center, radius [m]; "ring": center, inner,
    radius [m]; any of them with layout "lattice" (spacing dx) or, for circle/ring,
    "polar" (n_radial x n_tangential particles, masses from the sector areas);
    "file": path to a .npy/.csv of positions (N, D) relative to the scene file; "run":
    the particles of phase ``run_phase`` in frame ``frame`` of the run at ``path``.
    ``fields``: initial-field expressions (sphkit.scene.initial).
    """

    shape: str
    lower: tuple[float, ...] = ()
    upper: tuple[float, ...] = ()
    center: tuple[float, ...] = ()
    radius: float = 0.0
    inner: float = 0.0
    layout: str = "lattice"
    n_radial: int = 0
    n_tangential: int = 0
    path: str = ""
    inside_walls: bool = False       # drop particles closer than dx/2 to (or behind) the walls
    frame: int = -1                  # shape "run": the frame, and the phase in that run
    run_phase: str = ""
    fields: dict = field(default_factory=dict)   # name -> expression(s) (sphkit.scene.initial)


@dataclass(frozen=True, kw_only=True)
class Deposit:
    """A kernel-weighted point deposit of internal energy (sphkit.scene.initial):
    energy [J in 3D, J/m in 2D, J/m2 in 1D] at center [m], smoothing length radius [m]."""

    energy: float
    center: tuple[float, ...]
    radius: float


@dataclass(frozen=True, kw_only=True)
class Phase:
    """A material and where it starts. kind "liquid", "gas" or "sediment" (a saturated
    granular bed; ``viscosity`` is then the eroded-state viscosity and ``erosion`` the
    erosion model, None for a non-erodible bed)."""

    name: str
    kind: str
    eos: Any                         # an EquationOfState
    regions: tuple[Region, ...]
    viscosity: float = 0.0           # dynamic viscosity [Pa s]; 0 -> no laminar term
    viscous_update: str = "explicit"  # "implicit": backward Euler with implicit phases and walls
    alpha: float = 0.0               # Monaghan artificial viscosity (0, 0) -> no term
    beta: float = 0.0
    pressure_smoothing: float = 0.0  # theta_p; 0 -> no smoothing stage
    pressure_smoothing_form: str = "sphera"   # "sphera": x c0 dt/h; "paper": eq. 7 as printed
    xsph: float = 0.0                # XSPH eps; 0 -> no XSPH
    erosion: "Erosion | None" = None  # sediment only: [phases.<name>.erosion]
    initial: str = "rest"            # "rest" (rho = rho0) or "hydrostatic"
    velocity: tuple[float, ...] = ()
    initial_flow: Any = None         # an analytic flow (sphkit.scene.flows), replaces velocity
    terms_add: dict = field(default_factory=dict)   # term key -> its options (on-request terms)
    terms_remove: tuple[str, ...] = ()              # term keys left out for this phase
    deposit: "Deposit | None" = None                # a point energy deposit (energy laws)
    h_mode: str = "fixed"            # "adaptive" / "grad-h": h_i = eta (m_i/rho_i)^(1/D) (sphkit.scene.adaptive)
    eta: float = 0.0                 # its factor [-]; 0: the scene's h_over_dx
    cavitation_pressure: float | None = None   # pressure floor [Pa] (sphkit.terms.cavitation)

    @property
    def adaptive(self) -> bool:
        """Per-particle h (either scheme: "adaptive" or "grad-h")."""
        return self.h_mode in ("adaptive", "grad-h")

    @property
    def grad_h(self) -> bool:
        """Per-particle h by grad-h SPH (summation density; sphkit.grad_h)."""
        return self.h_mode == "grad-h"


@dataclass(frozen=True, kw_only=True)
class Walls:
    """Solid walls. model "dummy-particles" (Adami et al. 2012) or "semi-analytic" (Di
    Monaco et al. 2011). The tank is the box [lower, upper] whose interior holds the fluid
    (open_top leaves the upper side of the last axis open); walls may instead be a 2D
    polyline (fluid to the left of the direction of travel) or a geometry file (2D path:
    DXF/SVG; 3D mesh: STL/OBJ/PLY) read with trimesh. Along a periodic axis of the domain
    there is no wall: dummy layers span the whole period.

    velocity (dummy-particle tank boxes): prescribed constant velocities [m/s] of wall
    sides, as pairs (side, vector) with side "x_lower", "x_upper", "y_lower", ... (the face
    of the tank at lower/upper along that axis). The vector must be tangential to the side
    (a side slides in its own plane, like a belt: its particles keep their positions and
    carry the velocity, which enters every wall term, e.g. the no-slip extrapolation).
    Sides not listed are at rest."""

    model: str
    lower: tuple[float, ...] = ()
    upper: tuple[float, ...] = ()
    open_top: bool = True
    layers: int = 0                  # dummy: 0 -> enough to fill the kernel support
    fluid: str = ""                  # dummy: phase whose EOS sets the wall density
    polyline: tuple[tuple[float, ...], ...] = ()   # semi-analytic, 2D: points [m]
    closed: bool = False             # polyline: join the last point to the first
    file: str = ""                   # semi-analytic: geometry file (relative to the scene)
    allow_open: bool = False         # a 3D mesh may have holes (e.g. open-top tank)
    fluid_inside: bool = True        # closed polyline/mesh: the fluid is inside it
    slip: str = "no-slip"            # semi-analytic: "no-slip" or "free-slip"
    order: int = 4                   # semi-analytic: Gauss points per angular piece
    velocity: tuple[tuple[str, tuple[float, ...]], ...] = ()   # dummy boxes: moving sides


@dataclass(frozen=True, kw_only=True)
class Outlet:
    """An open section: fluid particles that end a step inside the box [lower, upper] [m]
    (beyond an opening of the walls) are drained and counted (sphkit.outlets).

    With a ``discharge`` q0 [m^3/s; m^2/s per metre of width in 2D] the first ``buffer``
    metres of the box along the outward axis ``direction`` (+-1 on one axis) are a
    prescribed-velocity buffer and only particles past it are drained."""

    name: str
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    discharge: float | None = None
    direction: tuple[float, ...] | None = None
    buffer: float = 0.0


@dataclass(frozen=True, kw_only=True)
class Gauge:
    name: str
    position: tuple[float, ...]


@dataclass(frozen=True, kw_only=True)
class Scene:
    name: str
    description: str
    dimension: int
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    dx: float
    h_over_dx: float
    kernel: str
    integrator: str
    cfl: float
    t_end: float
    neighbour_search: str
    gravity: tuple[float, ...]
    output_dt: float
    gauge_dt: float
    phases: tuple[Phase, ...]
    walls: Walls | None
    outlets: tuple[Outlet, ...] = ()   # open sections (sphkit.outlets)
    integrator_options: tuple[tuple[str, Any], ...] = ()   # (key, value) of the scheme's own keys
    gauges: tuple[Gauge, ...] = ()
    periodic: tuple[bool, ...] = ()  # per axis: wraps with period upper - lower (() = none)
    source: str = "<dict>"           # file the scene came from (for messages)
    text: str = ""                   # the TOML text (stored in the result file)
    base_dir: str = "."
    raw: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def h(self) -> float:
        return self.h_over_dx * self.dx

    def phase(self, name: str) -> Phase:
        for p in self.phases:
            if p.name == name:
                return p
        raise KeyError(name)


@dataclass(frozen=True, kw_only=True)
class Erosion:
    """Erosion model of a sediment phase (``[phases.<name>.erosion]``): the model's key
    (``sphkit.erosion.base.MODELS``), the eroding liquid phase, the grain/water data
    (defaults: ``sphkit.erosion.SedimentProperties``, SI units; rho_sat defaults to the
    phase's eos.rho0) and the model's own options, as its class read them (e.g. the
    Shields model's curve, log_law and slope); an option reads as an attribute too
    (``erosion.curve``)."""

    model: str = "shields"
    fluid: str = ""                  # the liquid phase whose shear erodes the bed
    properties: Any = None           # a SedimentProperties
    options: tuple[tuple[str, Any], ...] = ()   # (key, value) pairs of the model's options
    avalanche: Any = None            # sphkit.erosion.avalanche.Avalanche, or None: no slope failure

    def __getattr__(self, name):
        if not name.startswith("_") and name != "options":
            for key, value in self.options:
                if key == name:
                    return value
        raise AttributeError(f"{type(self).__name__} has no attribute or option {name!r}")
