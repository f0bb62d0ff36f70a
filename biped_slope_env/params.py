"""Every number a user varies: the robot, the gait, the gains and the simulation's tick.

The controller's own rule thresholds, the MuJoCo model's geometry, the fall definition and the
terrain family's limits are module constants beside what they define; ``docs/controller.md``
("Where the numbers live") lists each, and why it lives there.

Units are in the field names: ``_m`` metres, ``_kg`` kilograms, ``_s`` seconds, ``_rad``
radians, ``_deg`` degrees, ``_nm`` newton-metres, ``_kgm2`` kg·m², ``_rad_s`` rad/s.

The link-mass model is the paper's Table 1 (a point mass at the distal end of each link of
the chain from the support foot to the swing sole). The physical robot is symmetric, so the
same numbers describe both legs:

========  =====================================  ===========  ==================
link      what it is                             length [m]   mass at its end
========  =====================================  ===========  ==================
0         support foot: sole point -> ankle      L0 = 0.080   M0 = 3.6 (ankle)
1         support shank                          L1 = 0.160   M1 = 3.6 (knee)
2         support thigh                          L2 = 0.160   M2 = 7.2 (hip)
3         torso (a branch at the hip)            L3 = 0.216   M3 = 0.5 (torso top)
4         swing thigh                            L4 = 0.160   M4 = 3.6 (knee)
5         swing shank                            L5 = 0.160   M5 = 3.6 (ankle)
6         swing foot: ankle -> sole point        L6 = 0.080   M6 = 0.6 (sole point)
7, 8      toe / heel from the sole point         L7 = 0.160   L8 = 0.080
========  =====================================  ===========  ==================

The table omits the support foot's own 0.6 kg (it is the manipulator's base); the simulated
robot has both feet and the controller's COG includes it (``sole_mass_kg``).

Every dataclass is frozen and validated on construction: a bad value is a ``ValueError``
naming the field and what is allowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

__all__ = [
    "RobotParams",
    "GaitParams",
    "Gains",
    "SimParams",
    "Params",
    "DEFAULT_PARAMS",
]


def _check_positive(obj, names: tuple[str, ...], allow_zero: bool = False) -> None:
    for name in names:
        value = getattr(obj, name)
        ok = isinstance(value, (int, float)) and math.isfinite(value)
        ok = ok and (value >= 0 if allow_zero else value > 0)
        if not ok:
            rule = ">= 0" if allow_zero else "> 0"
            raise ValueError(
                f"{type(obj).__name__}.{name} = {value!r}: must be a finite number {rule}"
            )


@dataclass(frozen=True)
class RobotParams:
    """Table 1 plus what the paper leaves to the builder (foot, actuators)."""

    # Table 1, link lengths [m]
    L0_m: float = 0.080  # sole point -> ankle (both feet)
    L1_m: float = 0.160  # shank
    L2_m: float = 0.160  # thigh
    L3_m: float = 0.216  # torso: hip -> torso top
    L7_toe_m: float = 0.160  # sole point -> toe, along the sole
    L8_heel_m: float = 0.080  # sole point -> heel, along the sole
    # Table 1, point masses [kg]
    ankle_mass_kg: float = 3.6  # M0 and M5
    knee_mass_kg: float = 3.6  # M1 and M4
    hip_mass_kg: float = 7.2  # M2
    torso_mass_kg: float = 0.5  # M3
    sole_mass_kg: float = 0.6  # M6 (and the support foot's, omitted from Table 1)
    # Actuators (the paper gives none): motor torque limit and reflected rotor inertia.
    hip_torque_limit_nm: float = 60.0
    knee_torque_limit_nm: float = 60.0
    ankle_torque_limit_nm: float = 40.0
    armature_kgm2: float = 0.1  # reflected rotor inertia of every joint
    joint_damping_nms: float = 0.0  # viscous friction in the joints [N·m·s/rad]
    # Contact with the ground
    friction: float = 1.0  # sliding friction coefficient, foot on ground
    # Touch sensor: a contact normal force above this counts as "on" [N]
    touch_threshold_n: float = 2.0
    # ... and a sensor changes state only once its reading has disagreed with it this long [s]
    # (0: the raw reading). Against force noise: 0.5 N of it gives single-tick spikes over the
    # threshold that the controller takes for landings; 2 ms removes them (docs/controller.md,
    # "Sensor noise"). Off by default: the benchmark's sensors are exact.
    touch_debounce_s: float = 0.0

    def __post_init__(self) -> None:
        _check_positive(
            self,
            (
                "L0_m", "L1_m", "L2_m", "L3_m", "L7_toe_m", "L8_heel_m",
                "ankle_mass_kg", "knee_mass_kg", "hip_mass_kg", "torso_mass_kg",
                "sole_mass_kg", "hip_torque_limit_nm", "knee_torque_limit_nm",
                "ankle_torque_limit_nm", "armature_kgm2", "friction", "touch_threshold_n",
            ),
        )
        _check_positive(self, ("joint_damping_nms", "touch_debounce_s"), allow_zero=True)

    @property
    def leg_m(self) -> float:
        """Hip to ankle with the knee straight [m]."""
        return self.L1_m + self.L2_m

    @property
    def total_mass_kg(self) -> float:
        """Both legs, hip and torso [kg] (23.3 kg for Table 1)."""
        leg = self.knee_mass_kg + self.ankle_mass_kg + self.sole_mass_kg
        return 2.0 * leg + self.hip_mass_kg + self.torso_mass_kg

    @property
    def torque_limits_nm(self) -> tuple[float, float, float]:
        """(hip, knee, ankle) torque limits [N·m], the same for both legs."""
        return (self.hip_torque_limit_nm, self.knee_torque_limit_nm, self.ankle_torque_limit_nm)


@dataclass(frozen=True)
class GaitParams:
    """The swing-tip reference of Eq. 2-3 and what the paper leaves out around it."""

    D_m: float = 0.20  # one step: the swing sole moves from -D/2 to +D/2 (Eq. 2)
    H_m: float = 0.05  # peak height of the swing sole above the support plane (Eq. 3)
    T_s: float = 3.0  # swing period (Eq. 2)
    # Choices the paper does not state (see controller/walker.py):
    hip_height_m: float = 0.37  # initial hip height above the soles; sets the COG target
    double_support_s: float = 0.3  # both feet down, joints damped, before roles swap
    settle_s: float = 0.5  # double support at the very start
    blend_s: float = 0.6  # blend from the measured swing-foot pose into Eq. 2-3
    descend_speed_m_s: float = 0.02  # after T, keep lowering the foot until it touches

    def __post_init__(self) -> None:
        _check_positive(self, ("D_m", "T_s", "hip_height_m", "descend_speed_m_s"))
        _check_positive(
            self, ("H_m", "double_support_s", "settle_s", "blend_s"), allow_zero=True
        )

    def course_time_limit_s(self, steps: int) -> float:
        """Time allowed for a course of ``steps`` steps: the settle, then per step the swing,
        double support and a margin for hovering and descending (max(1 s, T/2)).

        The one time limit: the env truncates at it, and ``run_episode`` stops there.
        """
        return self.settle_s + steps * (self.T_s + self.double_support_s
                                        + max(1.0, 0.5 * self.T_s))


@dataclass(frozen=True)
class Gains:
    """Hand-tuned gains: the zero action of the environment.

    ``k1..k5`` weigh the five performance functions of Eq. 6-12 (damping, COG height, COG x,
    torso angle, swing-foot angle). Their scales differ by orders of magnitude because, projected
    into the null space, COG height is far less sensitive than the link angles.
    """

    Kp: float = 900.0  # tip position gain of Eq. 4 [1/s²]
    Kv: float = 60.0  # tip velocity gain of Eq. 4 [1/s]
    k1: float = 20.0  # damping, Eq. 6 [1/s]
    k2: float = 2.0e5  # COG height, Eq. 7 [1/(m² s²)]
    k3: float = 1.0e4  # COG x, Eq. 8 [1/(m² s²)]
    k4: float = 400.0  # torso upright, Eq. 9 [1/s²]
    k5: float = 1600.0  # swing-foot link angle, Eq. 11 [1/s²]
    omega_ref_rad_s: float = 0.4  # angular velocity of the arched reference, Eq. 13-18
    dob_cutoff_rad_s: float = 300.0  # disturbance-observer low-pass cutoff g

    def __post_init__(self) -> None:
        _check_positive(self, tuple(f.name for f in fields(self)))

    @property
    def k(self) -> tuple[float, float, float, float, float]:
        return (self.k1, self.k2, self.k3, self.k4, self.k5)


# the gains the env's actions retune, in action order (env.GAIN_NAMES): a field of Gains each
TUNABLE_GAINS = ("k1", "k2", "k3", "k4", "k5", "omega_ref_rad_s")


@dataclass(frozen=True)
class SimParams:
    """Timing of physics and control (one control tick per physics step)."""

    dt_s: float = 0.0005  # physics and control tick [s]

    def __post_init__(self) -> None:
        _check_positive(self, ("dt_s",))
        if self.dt_s > 0.002:
            raise ValueError(f"SimParams.dt_s = {self.dt_s}: must be <= 0.002 s")


@dataclass(frozen=True)
class Params:
    """Everything, in one frozen object: ``Params(gait=GaitParams(T_s=1.5))``."""

    robot: RobotParams = field(default_factory=RobotParams)
    gait: GaitParams = field(default_factory=GaitParams)
    gains: Gains = field(default_factory=Gains)
    sim: SimParams = field(default_factory=SimParams)

    def __post_init__(self) -> None:
        for name, cls in (("robot", RobotParams), ("gait", GaitParams), ("gains", Gains),
                          ("sim", SimParams)):
            if not isinstance(getattr(self, name), cls):
                raise ValueError(f"Params.{name} must be a {cls.__name__}")
        r, g = self.robot, self.gait
        if not r.leg_m * 0.5 < g.hip_height_m - r.L0_m < r.leg_m:
            raise ValueError(
                f"GaitParams.hip_height_m = {g.hip_height_m}: the hip must sit between "
                f"{r.L0_m + 0.5 * r.leg_m:.3f} and {r.L0_m + r.leg_m:.3f} m above the soles"
            )
        if g.D_m / 2 >= r.leg_m:
            raise ValueError(f"GaitParams.D_m = {g.D_m}: a step must be shorter than 2 legs")

    def with_gains(self, **changes: float) -> Params:
        return replace(self, gains=replace(self.gains, **changes))


DEFAULT_PARAMS = Params()
