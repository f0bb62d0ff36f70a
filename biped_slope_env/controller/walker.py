"""The gait state machine: encoders, touch sensors and time in, joint torques out.

One step (support leg fixed, the other leg swings):

``SWING``     Eq. 2-3 rotated by the support plane's estimate (Eq. 20), blended from where the
              foot really is; PD of Eq. 4; Eq. 5-12 give the joint accelerations; the DOB makes
              them hold. After T the foot keeps descending until a touch sensor fires.
``ARC``       Toe first (upslope) or heel first (downslope): the arched reference of Eq. 13-18
              about the touching point, with θ6 in the primary task (3 rows), until the other
              end touches. If the rotation is blocked (the foot straddles a ridge, the angle
              error exceeds ``ARC_BLOCK_RAD``) the arc stops and the foot is taken as landed.
``DOUBLE``    Both ends of the swing foot touch: the slope estimate is the foot's angle
              (Eq. 19) refined while the foot settles; joints are damped (no position servo
              pushing on the closed chain: a DOB holding a grounded foot winds up). After
              ``double_support_s`` (earlier if the robot rocks back onto the landed heel
              alone, "Rocking back in double support") the roles swap; the landed foot
              becomes the base with α_s = its estimate, and the next step's reference is
              rotated by it (Eq. 20).

The controller's own frame has its origin at the support sole point, x forward and y up as it
believes them (its only notion of "up" is the chain of encoder angles from a support foot
whose inclination it estimated). It never sees the simulator.

Flat-ground drift, and the estimate refined in double support
-------------------------------------------------------------
The paper reads the slope at the instant of heel strike. On a sampled touch sensor the heel
"touches" while the sole is still rotating and the contact is still compressing, and each step
inherits the previous step's error (the estimate is dead reckoning through the support foot).
Instead, the estimate is the mean foot angle over the last ``ESTIMATE_WINDOW_S`` of double
support, while all four touch sensors report contact (both soles flat, so the chain's base
angle is right and the landed foot's angle is the ground's); the
heel-strike value (the paper's Eq. 19) is kept beside it in the record.

Downslopes: where the paper is thin, and what this controller does
------------------------------------------------------------------
The paper only says the upslope method "can be extended" to the heel. Taken literally, the
heel-first arc rotates the foot toe-down about its heel; when the foot straddles the slope's
ridge the ridge blocks that rotation. Measured on this model at -3°: the arc pressed the swing
foot into the ridge, the reaction rolled the support foot 5.9° toe-up (invisible to encoders),
and the estimate read -8.8°. What this controller does, with the robot's own sensors only:

1. the arc stops as soon as the support foot rocks: a support touch sensor that was on when
   the arc began stays off for ``ROCK_DEBOUNCE_S``. It also stops when the rotation is blocked
   (foot-angle error over ``ARC_BLOCK_RAD``), and when the end it turns about has been off the
   ground for ``ROCK_DEBOUNCE_S`` ("The pivot lifts", below). A stopped arc whose other end
   never touches lands after ``ARC_BLOCKED_LAND_S``;
2. in single support, an inclinometer built from the swing leg's own torques
   (``inclinometer.py``) measures gravity's direction in the controller's frame. Once its
   reading has settled (``INCL_WINDOW_S`` with a spread under ``INCL_SPREAD_RAD``) and differs
   from α_s by more than ``REANCHOR_DEADBAND_RAD``, α_s moves towards it at
   ``REANCHOR_RATE_RAD_S``, and with it the swing plan (Eq. 20) and the torso and COG targets.
   This catches a support foot that rolled over the ridge;
3. while a correction larger than ``PAUSE_ABOVE_RAD`` is due, the swing clock is held (the
   foot hovers), at most ``MAX_PAUSE_S`` per step. The first foot on the slope therefore lands
   with a good estimate.

Measured (benchmarks/slope_range.py): -3, -5, -7.18 and -10° walk 10 steps with every on-slope
estimate within 0.10°. Item 2 also bounds the flat-ground drift: every landing within 0.1°.

The ridge anywhere: re-placing a straddling foot
------------------------------------------------
Items 1-3 worked only for ridges in some places. Moving the start of a downslope in 1 cm steps
(``slope_range.py --sweep``) showed the failures in bands 0.1 m apart, one step. Each band is a
ridge 2-4 cm ahead of a landing foot's sole point, just behind the sole's centre. What the
robot senses there:

- the swing foot's heel touches (on the flat before the ridge);
- the heel-first arc is blocked at once, because the flat part of the sole is down;
- the toe sensor never comes on: the toe hangs over the drop;
- the estimate stays at the flat's 0°.

The foot then rests on its heel and the ridge's edge. In its single support the COG target
moves forward (to the midpoint of the soles, about 9 cm ahead of the sole point), crosses the
ridge, and the foot rolls over it. That roll is the fall: the support foot's heel sensor goes
off, its pitch runs -1, -3, -5, -8° in 0.4 s, and the torso follows. Ridges further ahead are
crossed only near the next landing, and ridges behind the sole point tip the foot onto the
slope before weight is on it. Both walk.

A foot cannot avoid straddling: steps advance D/2 = 0.1 m and a foot is 0.24 m long, so two
or three landings cover every point of the ground. The controller therefore recognises the
straddle (heel on, toe finding no ground, the arc blocked, ``ARC_BLOCKED_LAND_S`` after the
arc stopped) and, before it puts weight on that foot, lifts it 2 cm and sets it down half a step
further on (``_replace_reference``: D/2 along the support plane over ``REPLACE_S``, then the
usual descent), once per step. A ridge 0-10 cm ahead of the sole point is then under the heel
half, or behind the foot. The foot lands heel-first on the slope, its arc brings the toe down,
and Eq. 19 reads the slope. If the ridge was further ahead, the re-placed foot still straddles,
with the ridge where the COG does not reach it in time. The robot needs nothing but its touch
sensors and the arc it already runs.

Measured (``python benchmarks/slope_range.py --sweep``, 1578 grounds, the README's heat map):
- every downslope from -3 to -12° walks from every start: 440/440, was 369/440;
- -13 to -15°: 126/132, was 65/132;
- valleys 45/45, steepening downslopes 36/36.

Ridges after an uphill do not: 12/45, was 19/45. When the two angles differ by 16° or more,
33 of 36 fall (17/45 with the weight transfer below, 23/45 with the stopped arc, 41/45 with
the rear foot released, "The foot on the edge").
Tried and rejected on the way (README, issue 13's note):
- holding the COG behind a straddling foot's sole point: the hip runs back as the swing leg
  swings forward, and the robot rocks onto its heel;
- pulling the COG back once the roll begins: too late;
- hurrying the swing once the roll begins: it helps at gentle slopes, but at -15° the roll
  starts with the swing.
- (for the ridges after an uphill, README "Still open (issue 13)", the patches in
  ``docs/experiments/``) probing the far plane with the toe after a second straddle: the foot
  gets there, but the edge located from the sole's two lines is 4 cm off and the COG cannot
  be brought past the edge with the rear foot down (its reach at a 0.19 m stance);
- sliding the straddling foot on its heel to the edge: an unloaded heel does not press its
  sensor over the 2 N threshold, so the edge is not felt;
- re-placing further than D/2 (0.12, 0.14 m): after the longer stance the COG is behind the
  new support's heel; holding the rear foot down until the COG is over it breaks the
  -9 to -15° downslopes that D/2 walks.

Weight transfer after a long step
---------------------------------
A re-placed foot lands a whole D (0.2 m) ahead of the support instead of D/2. At the end of
that double support the COG is still about midway, and with the usual swing start the new
support (the front foot) takes the weight with the COG behind its heel (measured: 9.6 cm
behind its sole point after a 0.22 m stance), so that foot rocks back; or the COG, moving on
during the swing, crosses the edge a straddling foot rests on. The paper's double support only
damps the joints. Now, when the two feet are more than ``TRANSFER_STANCE_M`` apart at the
swap (the rear sole point, from the encoders), the rear foot stays down (the swing clock is
held at its start, the tip reference is where the foot is) until the COG is
``TRANSFER_MARGIN_M`` ahead of the new support's heel, at most ``TRANSFER_MAX_S``. The COG
target is lowered by ``TRANSFER_LOWER_M`` meanwhile (and for the rest of that step): at the
nominal hip height a leg reaches 0.135 m from the hip horizontally, too little to carry the
COG over the front foot from a 0.2 m stance; 3 cm lower it reaches 0.186 m. Steps of D/2 never
trigger it: the flat and paper-case torques are bit-identical.

Measured (``python benchmarks/slope_range.py --sweep``, the README's table and heat map): -13
to -15° 131/132 (was 126/132), -20° 9/44 (was 5), ridges after an uphill 17/45 (was 12), and
nothing else changed (-3 to -12° 440/440, uphill +3 to +25° 525/528, +30° 41/44, valleys
45/45, steepening downslopes 36/36); on grounds the sweep does not walk
(``benchmarks/ridge_screen.py --validation``) ridges 12/49 -> 15/49, downslopes 44/44. Tried
on the way (``benchmarks/ridge_screen.py``; all three before the stance condition): without
it, a transfer after any step whose COG was behind the bound, the uphills fell in the full
sweep (+3 to +25° 456/528, +30° 4/44: an uphill gait's COG starts further back); without the
lowering the COG stops where the rear leg's reach ends and the -9 to -15° re-placements fell
(42/75 downslopes); lowered 5 cm instead of 3, they fell too ("hip too low", 38/75).

After any other step the rear foot also waits, but only until the COG is
``TRANSFER_SHORT_MARGIN_M`` (1 cm) ahead of the new support's heel, and the COG is not lowered.
This is for steep uphills, where steps shorten (0.07-0.08 m) and the COG can end the double
support behind the front foot's heel. Traced on +25° from 0.23 m (it fell at step 5): at the
swap the COG was 7.4 cm behind the new support's sole point, its heel 7.25 cm behind; the
rear foot lifted, the new support took the weight on its heel alone and rocked back (its
pitch 25° -> 70° in 1.3 s), "torso tilted". The earlier attempt above (a 3 cm margin after
any step, lowered) broke the uphills: lowering by 3 cm under a 25° slope is "hip too low"
(measured again: +22.5° 8/44, +25° 5/44). With 1 cm and no lowering, on the full sweep:
uphill +3 to +25° 525/528 -> 527/528 (+22.5° from 0.25 m and +25° from 0.23 and 0.53 m walk;
+25° from 0.38 m, which walked, falls at step 9: that landed foot had rocked 7° back before
the swap, which a wait for the COG does not mend), ridges and downslopes unchanged on the
screen. The margin was chosen between 1 and 2 cm (equal) on the sweep's +22.5 and +25° grounds;
on uphills the sweep does not walk (``benchmarks/ridge_screen.py --validation``: +21, +23.5
and +24°) it is close to neutral, 61/66 -> 62/66 (five gained, four lost).
On flat ground and the paper's case the COG is ahead of that bound at every swap, so their
torques stay bit-identical.

Rocking back in double support
------------------------------
The wait for the COG mends a new support that takes the weight on its heel; it cannot mend one
that has already left the ground. Traced on +25° from 0.38 m (per tick, the walker against the
plant's truth), which fell at step 9: the swing foot lands toe-first, its heel comes down, and
in the damped double support the robot rocks back. The rear foot stands on its toe and lifts,
the landed foot's toe lifts, and for 70 ms the robot stands on the landed foot's heel alone
(its pitch 25° -> 30°); then that heel lifts too and the robot falls back onto the rear heel.
At the swap the new support touches nothing, the swing begins with the robot on the other
foot's heel, and it falls backward ("torso tilted"). No joint is servoed in double support
(every one is damped, and the rear ankle's DOB runs with the foot's inertia alone,
``command.py``), so nothing resists the roll.

What the robot senses: the landed foot's heel sensor on, its toe sensor off, both rear sensors
off. Double support now ends once that has lasted ``ROCK_DEBOUNCE_S`` with the landed foot
rolled back ``ROLL_BACK_RAD`` against the rear foot (below, and why): the roles swap
early (the estimate is the touchdown's, Eq. 19, when the window at the end of double support
has not begun), and the swing's weight transfer servoes the COG forward over the new support
before the rear foot lifts (the wait above). Its ankle, now the chain's base, pushes the shank
forward, and the reaction brings the toe back down. Flagged as ``rocked_back`` in the step
record.

With the first version (heel alone for ``ROCK_DEBOUNCE_S``, nothing else) the full sweep
walked +25° from 0.38 m but lost +22.5° from 0.25 m, where the rule fired 40 ms into a double
support that began with the rear foot already nearly off and the landed foot not yet rolled
(0.8° against the rear foot); the normal 0.3 s double support recovers there. This version
also needs the landed foot to have rolled back ``ROLL_BACK_RAD`` (2°) against the rear foot
since touchdown (the encoders' Eq. 19 angle against the touchdown's): the robot is rocking,
not merely standing on that heel for a moment.

Measured (``python benchmarks/slope_range.py --sweep``, 1578 grounds, 24.6 min on 2 cores):
uphill +3 to +25° from every start 527/528 -> **528/528** (+25° from 0.38 m walks; the rule
fires there at steps 6 and 9), every other row unchanged (downslopes 440/440 and 132/132,
-20° 29/44, +30° 41/44, ridges 41/45, valleys 45/45, steepening 36/36); 28 grounds' numbers
moved (19 of them -17.5 and -20° downslopes). Flat, the paper's case, -7.18° and the env
episodes of ``benchmarks/torque_trace.py`` are bit-identical: no landing there trips it. The
2° was chosen on the sweep's grounds; on uphills it does not walk (``ridge_screen.py
--validation``: +21, +23.5, +24°) 62/66 -> 66/66, ridges and downslopes unchanged.

The pivot lifts: an arc that turns about an edge
-------------------------------------------------
A heel-first arc turns the foot toe-down about its heel. On a ridge after an uphill the foot
lands on its heel with the sole along the near plane and the edge under its front half. The
arc then cannot turn it about the heel; it turns it about the edge instead, and the heel lifts.
Traced on ``(0.25, +10°), (0.7, -6°)`` (the sole point 4.5 cm before the edge): both of the
swing foot's sensors went off, and its reaction rolled the support foot back on its heel,
+10° to +28° over 1.5 s. The arc's angle is relative to the support foot, so it kept tracking
("blocked" never fired), and the support's toe had been off when the arc began, so "rocking"
did not fire either. The foot was taken as landed, with an estimate of -26.9° for a +10°
plane, and the robot fell in the next swing. Now the arc also stops once its pivot end has
been off for ``ROCK_DEBOUNCE_S``: the foot is resting on something between its ends. A
stopped heel-first arc whose toe finds no ground is the straddle above, so the foot is
re-placed. Flat, paper-case and downslope (-7.18°) torques are bit-identical
(``benchmarks/torque_trace.py``).

Measured on the full sweep (the README's table, with the wait after every step below): ridges
17/45 -> 23/45 (+12° then -12° 0 -> 2 of 9, +10° then -6° 0 -> 3, +6° then -10° 4 -> 5),
nothing else fell that walked. On the ridge screen alone it was the whole gain: 17 -> 23, the
screen's 75 downslopes all walked.

The foot on the edge: the rear foot released
--------------------------------------------
After the stopped arc 22 of the sweep's 45 ridges still fell, all the same way: the re-placed
foot lands straddling again (its heel 2-11 cm before the edge; in 19 of them the first
straddle had the edge 13.5-19 cm ahead of the heel, and half a step does not bring the heel
past it), resting on its heel and the edge. What the robot senses there: the re-placed foot's
heel sensor on, its heel-first arc stopped, its toe finding no ground (``ARC_BLOCKED_LAND_S``
after the stop). Traced on ``(0.25, +8°), (0.55, -8°)`` (the walker's state against the
plant's truth): the heel 6 cm before the edge, the rear foot lifted at the usual bound, and
the front foot rolled over the edge in single support, +8° to -52° in 0.6 s. Holding the rear
foot down longer does not help: servoed to its place in the front foot's frame, it props that
foot up, and the COG stopped 1 cm before the edge for the whole 2 s wait.

Such a landing is now flagged (``on_edge`` in the step record). The rear foot waits until the
COG is ``EDGE_MARGIN_M`` (15 cm) ahead of that foot's heel, at most ``TRANSFER_MAX_S``, and
once the COG is ``RELEASE_MARGIN_M`` ahead of that heel (over the foot) it is *released*: its
position reference follows it (no position servo), and its velocity reference rises off the
support plane at ``RELEASE_CLIMB_M_S``. The front foot then takes the weight, rolls over the
edge onto the far plane while the rear foot leaves, and the inclinometer (item 2 above)
re-anchors α_s during the swing (+7.8° -> -8.0° on the traced ground, which now walks). The
robot never locates the edge; it lets the weight find it.

When the edge is far ahead of the heel the foot carries the COG without rolling, and the
released COG stops short of the bound: traced on ``(0.3, +6°), (0.7, -9°)`` (issue 13's own
up-then-down ground), the heel 10.8 cm before the edge, the hip reached the edge in 0.6 s and
stayed there for the rest of the 2 s wait on one foot; the swing then began with the COG on
the edge, the foot rolled 0.8 s into it with the swing foot far behind, and the robot fell at
step 6. So a released wait also ends once the COG has advanced less than ``EDGE_STALL_M`` in
``EDGE_STALL_S`` (the clock runs only while the COG is past the release bound, so that a rear
foot still propping is never hurried): that foot is an ordinary support, and the rear foot
swings. 0.5 s was chosen against 0.3 s on three ridges (0.3 s lost ``(0.25, +10°), (0.55,
-6°)``), then checked on the screen and ``val`` (below).

Why the heel bound. Released at once (the COG wherever it is), the sweep's ridges walked as well,
but at faster gaits (``val``, T 1.0-3.0 s) the hand-tuned gains fell from 0.59 to 0.48: at
T = 1.76 s on -9.5° from 0.33 m the re-placed foot's heel was 1.4 cm before the edge with the
COG behind it at the swap, the rear foot (released) yielded when the robot rocked back onto
it, and the front foot pitched back 44°. Held until the COG is over the front heel, the rear
foot props it as before. The bound was chosen on the sweep's ridges (``benchmarks/
ridge_screen.py``) and ``val`` together, COG ahead of the heel by (ridges of 45, ``val``):
-∞ (at once) 38, 0.48; -6 cm 38, 0.51; -3 cm 38, 0.51; **0 cm 38, 0.62**; +1 cm 35, 0.65;
+3 cm 28, 0.63 (main before this: 23, 0.59); all without the stall rule (above), which
took 0 cm to 41, 0.63. Re-engaging the servo when the released foot
touches again (a rock back) instead does not discriminate: on the ridges the released foot
touches again too, and they fell as before (22/45).

Measured (``python benchmarks/slope_range.py --sweep``, 20.5 min, nothing else running):
ridges 23/45 -> 41/45 (+4/-4, +8/-8, +10/-6 and +6/-10 9/9 each; +12/-12 5/9), -13 to -15°
131/132 -> 132/132, -20° 9/44 -> 29/44, everything else unchanged (-3 to -12° 440/440, uphill
527/528, +30° 41/44, valleys 45/45, steepening downslopes 36/36). Without the stall rule the
same sweep gave ridges 38/45 and -13 to -15° 128/132. On grounds the sweep does not walk
(``ridge_screen.py --validation``) ridges 17/49 -> 41/49, downslopes 44/44, uphills 62/66;
``val``'s hand-tuned success 0.59 -> 0.63. Flat and paper-case torques are bit-identical
(``benchmarks/torque_trace.py``); -7.18° is not (a re-placement there straddles again: its
landings within 0.09°). What still falls: four of +12° then -12° (a 24° edge: released, the
robot pitches over the far foot's toe).

Noisy touch sensors: the debounce
---------------------------------
Every decision above hangs on the four touch sensors, and the paper's touch switches are binary.
Thresholding a noisy force instead (0.5 N of noise against the 2 N threshold) lets single-tick
spikes through: a swing foot "lands" in mid-air, and the estimate is that foot's angle there
(benchmarks/sensor_noise.py: estimates up to 12° off on the paper's 7.18°, 5 of 19 over 1°).
With ``RobotParams.touch_debounce_s`` a sensor changes state only once its reading has disagreed
with it for that long in a row (``gait._debounce``). 2 ms restores the noise-free precision at
0.5 and 1.0 N (0.06° mean, 0.10° max, no falls; without it, 1.0 N fells all 4 episodes). It is off
by default so that the published results stay bit-for-bit reproducible.

Where the code is
-----------------
The phases above run compiled, one call per tick (``gait.py``, which also holds the constants
named here and lays out the workspace, ``gait.WORKSPACE``); this class allocates the workspace,
fills its configuration blocks by name (``Const``, ``Cfg``, ``Gain``) and reads the controller's
beliefs back from it. It used to be the Python
state machine itself, which cost 25 µs a tick against the physics' 17-24 µs; the compiled one
gives the same torques to the last bit (issue 5's check: the paper case, -7.18° and flat, and
env episodes with noise and changing gains).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from ..params import Gains, Params
from . import compile_notice, gait
from .command import Const
from .dob import DisturbanceObserver
from .gains import write_gains
from .gait import Cfg, State, gait_tick, start_step, workspace_views
from .kinematics import PERM, SIGN, ChainModel, ChainState, compute
from .nullspace import TH3_D, Target

__all__ = ["Walker", "Phase", "StepRecord"]


class Phase(IntEnum):
    SETTLE = gait.SETTLE
    SWING = gait.SWING
    ARC = gait.ARC
    DOUBLE = gait.DOUBLE


@dataclass
class StepRecord:
    """What the controller knew at the end of one step (its own estimates only)."""

    step: int
    t_land_s: float  # time both ends of the swing foot touched
    first_contact: str  # "toe", "heel" or "flat"
    heel_strike_deg: float  # Eq. 19 at the second touch (the paper's estimate)
    estimate_deg: float  # the estimate taken as the new support plane
    support: int  # the leg that lands and becomes the support (0 left, 1 right)
    arc_blocked: bool = False
    replaced: bool = False  # it first straddled a ridge, and was lifted and set down further on
    on_edge: bool = False  # ... and straddled again: it rested on the edge, the rear foot released
    rocked_back: bool = False  # double support ended early: the robot rocked back onto its heel


def _state(index: int, doc: str, kind=float):
    return property(lambda self: kind(self._s[index]), doc=doc)


class Walker:
    """The paper's controller. ``step(t, q, qd, touch)`` returns torques (physical order)."""

    def __init__(self, params: Params, model_mass_scale: float = 1.0,
                 dob_inertia_scale: float = 1.0) -> None:
        compile_notice()
        self.params = params
        self.model = ChainModel(params.robot, mass_scale=model_mass_scale)
        r, g, dt = params.robot, params.gait, params.sim.dt_s
        incl_n = max(1, int(round(gait.INCL_WINDOW_S / (gait.INCL_EVERY * dt))))
        self._ws = np.zeros(gait.workspace_size(incl_n))
        w = self._w = workspace_views(self._ws)  # the blocks by name (gait.WORKSPACE)
        self._s, self._ref, self._gains, self._targets = w.state, w.ref, w.gains, w.targets
        self.kin = ChainState(w.kin)
        self.dob = DisturbanceObserver(params.gains.dob_cutoff_rad_s, dt,
                                       np.array(r.torque_limits_nm * 2), w.dob_state, w.dob_scal)
        self._tau = self.dob.tau
        self.touch_threshold = r.touch_threshold_n
        w.sign[:] = SIGN
        w.model[:] = self.model.vec
        c = w.consts
        c[Const.sole_center_m] = self.model.sole_center_m
        c[Const.cog_step_m] = gait.COG_RATE_M_S * dt
        c[Const.armature_kgm2] = self.model.armature
        c[Const.foot_inertia_kgm2] = r.sole_mass_kg * r.L0_m**2
        c[Const.dob_inertia_scale] = dob_inertia_scale
        for name, value in (("settle_s", g.settle_s), ("double_s", g.double_support_s),
                            ("T_s", g.T_s), ("D_m", g.D_m), ("H_m", g.H_m),
                            ("descend_m_s", g.descend_speed_m_s), ("blend_s", g.blend_s),
                            ("toe_m", self.model.toe_m), ("heel_m", self.model.heel_m),
                            ("touch_n", r.touch_threshold_n),
                            ("armature_kgm2", self.model.armature),
                            ("debounce_ticks", max(1, round(r.touch_debounce_s / dt)))):
            w.cfg[Cfg[name]] = value
        self.set_gains(params.gains)
        self.reset(np.zeros(6), np.zeros(6))

    # --- configuration ---------------------------------------------------------------------
    def set_gains(self, gains: Gains) -> None:
        """Gains in force from now on (the env changes them once per decision period)."""
        self.gains = gains
        write_gains(self._gains, gains)  # by name: gains.Gain
        self.dob.set_cutoff(gains.dob_cutoff_rad_s)

    def reset(self, q: np.ndarray, qd: np.ndarray, support: int = 1) -> None:
        """Start standing in double support on ground known to be flat (α_s = 0)."""
        s = self._s
        s[:] = 0.0
        self._w.touch[:] = 0.0
        s[State.support] = support
        s[State.phase] = gait.SETTLE
        self.records: list[StepRecord] = []
        self.dob.reset(qd)
        compute(self.model, self.kin, 0.0, q, qd, support)
        # COG-height target: the standing posture's height above the support plane
        t = self._targets
        t[Target.h0] = self.kin.cog[1]
        t[Target.sx_d] = self.kin.cog[0]
        t[Target.sy_d] = t[Target.h0]
        t[Target.th6_d] = self.kin.th[6]
        t[Target.h_drop] = 0.0
        start_step(0.0, s, self.kin.views, t)

    # --- the tick ---------------------------------------------------------------------------
    def step(self, t: float, q: np.ndarray, qd: np.ndarray, touch: np.ndarray,
             out: np.ndarray | None = None) -> np.ndarray:
        """Torques for this tick (physical order, N·m; see ``gait.gait_tick``).

        Returns a view of the observer's torques; ``out`` (6 floats, e.g. the actuators' input
        buffer) receives a copy as well.
        """
        tau = self._tau
        if gait_tick(t, q, qd, touch, self._ws, PERM, tau if out is None else out):
            s = self._s
            self.records.append(StepRecord(
                step=int(s[State.rec_step]), t_land_s=float(s[State.rec_t_land]),
                first_contact=gait.FIRST_CONTACT[int(s[State.rec_first])],
                heel_strike_deg=math.degrees(s[State.rec_heel_strike]),
                estimate_deg=math.degrees(s[State.rec_est]), support=int(s[State.rec_support]),
                arc_blocked=bool(s[State.rec_blocked]), replaced=bool(s[State.rec_replaced]),
                on_edge=bool(s[State.rec_on_edge]),
                rocked_back=bool(s[State.rec_rocked_back])))
        return tau

    # --- what the controller believes (read from its state) ---------------------------------
    support = _state(State.support, "support leg (0 left, 1 right)", int)
    alpha = _state(State.alpha, "support plane inclination estimate α_s [rad]")
    sx_d = property(lambda self: float(self._targets[Target.sx_d]), doc="COG x target [m]")
    sy_d = property(lambda self: float(self._targets[Target.sy_d]), doc="COG y target [m]")

    @property
    def mechanical_work_j(self) -> float:
        """Σ_j |τ_j q̇_j| dt of the torques applied since ``reset`` [J]."""
        return self.dob.work

    @property
    def phase(self) -> Phase:
        return Phase(int(self._s[State.phase]))

    @property
    def swing(self) -> int:
        return 1 - self.support

    @property
    def slope_estimate_deg(self) -> float:
        """The support plane's inclination as the controller believes it [deg]."""
        return math.degrees(self._s[State.alpha])

    @property
    def tip_reference(self) -> np.ndarray:
        """Task reference rows x, ẋ, ẍ of (tip x, tip y [m], θ6 [rad]) (valid in single support)."""
        return self._ref

    @property
    def swing_clock(self) -> float:
        """Time into the current swing, pauses excluded, as a fraction of T (0 outside swing)."""
        s = self._s
        if int(s[State.phase]) in (gait.SWING, gait.ARC):
            return float((s[State.t_prev] - s[State.t_step] - s[State.paused_s])
                         / self.params.gait.T_s)
        return 0.0

    def tracking_errors(self) -> tuple[float, float, float, float, float, float]:
        """The controller's own errors: tip x, tip y [m], COG x, COG y [m], θ3, θ6 [rad].

        Tip and foot-angle errors are zero outside single support (no tip reference then).
        """
        k, ref, tg = self.kin, self._ref, self._targets
        moving = int(self._s[State.phase]) in (gait.SWING, gait.ARC)
        ex = ref[0, 0] - k.pts[7, 0] if moving else 0.0
        ey = ref[0, 1] - k.pts[7, 1] if moving else 0.0
        e6 = tg[Target.th6_d] - k.th[6] if moving else 0.0
        return (float(ex), float(ey), float(tg[Target.sx_d] - k.cog[0]),
                float(tg[Target.sy_d] - k.cog[1]), float(TH3_D - k.th[3]), float(e6))
