"""The robot in MuJoCo, built from ``params``: a planar floating base on its own two feet.

- Floating base: the torso body (hip point mass 7.2 kg, torso-top mass 0.5 kg at L3) with three
  unactuated joints ``root_x``, ``root_z`` (slides) and ``root_pitch`` (hinge). Nothing else
  holds the robot: no weld, no equality constraint; the feet stay put by contact and friction.
- Two legs, each ``thigh -> shank -> foot`` with hinges ``{L,R}_hip``, ``{L,R}_knee``,
  ``{L,R}_ankle`` about -y (counter-clockwise positive in the x-z plane, the paper's sense),
  point masses at the distal ends as in Table 1, a motor armature, and torque-limited motors.
- Feet 0.24 m long (toe 0.16 m, heel 0.08 m from the sole point under the ankle) with box soles
  and touch sensors at toe and heel; legs and feet do not collide with each other, only with
  the ground (and a fallen thigh or torso touches the ground too, which is how falls are seen).
- The ground: one box per terrain segment (``terrain.MAX_SEGMENTS + 1`` pre-allocated, and two
  more for a friction patch's edges), moved and resized by ``set_terrain`` between episodes
  without recompiling.
- Friction: MuJoCo takes the larger of a contact pair's two coefficients. Without a patch the
  soles and the ground share the episode's coefficient. A friction *patch* (a stretch of
  ground, slippery or grippy) is its own box, cut from the segment it lies on with the same
  surface; the soles' coefficient is then set to 0, so that every contact takes the ground's:
  the patch's where the foot stands on it, the episode's elsewhere. Nothing else of the
  contact changes (solref and solimp are mixed as before).

The plant exposes what the real robot's sensors give (``q``, ``qd``: encoders and joint
velocities, physical order; ``touch``: the four touch forces), the motors' inputs (``ctrl``),
and, for scoring and fall detection only, named ground-truth accessors in the manner of
dm_control's ``Physics`` (``hip_x_m()``, ``hip_z_m()``, ``torso_pitch_rad()``,
``foot_pitch_rad(side)``, ``sole_point(side)``, ``non_foot_ground_contact()``). The
controller sees only the former.
"""

from __future__ import annotations

import functools
import math

import mujoco
import numpy as np

from .params import Params
from .terrain import COURSE_END_M, MAX_SEGMENTS, MIN_START_M, Terrain

__all__ = ["Plant", "JOINTS", "TOUCH", "build_xml", "standing_posture"]

JOINTS = ("L_hip", "L_knee", "L_ankle", "R_hip", "R_knee", "R_ankle")
TOUCH = ("L_toe", "L_heel", "R_toe", "R_heel")
# the bodies whose geoms touching the ground mean a fall (every one with a colliding geom, but
# the feet)
BODY_CONTACT = ("torso", "torso_top", "L_thigh", "L_shank", "R_thigh", "R_shank")
N_GROUND = MAX_SEGMENTS + 3  # a box per segment, the flat start, a patch's two cuts
GROUND_THICKNESS_M = 0.1
GROUND_HALF_WIDTH_M = 0.4
SOLE_HALF_THICKNESS_M = 0.005
PAYLOAD_Z_M = 0.108  # a torso payload sits half-way up the torso (L3 / 2)
POINT_INERTIA = 1e-6  # rotational inertia given to each point mass [kg m²] (keeps M regular)
LEG_Y = {"L": 0.06, "R": -0.06}  # drawing offset of the legs in y (planar model: no effect)
ARENA = "4M"  # MuJoCo's arena for the data (stack, contacts), <size memory>


def _point(mass: float, z: float) -> str:
    i = POINT_INERTIA
    return f'<inertial pos="0 0 {z:.6f}" mass="{mass:.6f}" diaginertia="{i} {i} {i}"/>'


def build_xml(params: Params, payload_kg: float = 0.0, arena: str = ARENA) -> str:
    """MJCF of the robot and a pre-allocated ground, from the parameters."""
    r = params.robot
    limits = dict(hip=r.hip_torque_limit_nm, knee=r.knee_torque_limit_nm,
                  ankle=r.ankle_torque_limit_nm)
    toe, heel, L0 = r.L7_toe_m, r.L8_heel_m, r.L0_m
    sole_cx = 0.5 * (toe - heel)
    sole_hx = 0.5 * (toe + heel)
    legs = []
    for side, y in LEG_Y.items():
        legs.append(f"""
      <body name="{side}_thigh" pos="0 {y} 0">
        <joint name="{side}_hip" type="hinge" axis="0 -1 0"/>
        {_point(r.knee_mass_kg, -r.L2_m)}
        <geom name="{side}_thigh_g" type="capsule" fromto="0 0 0 0 0 {-r.L2_m}" size="0.018"
              rgba="0.30 0.45 0.75 1" class="body"/>
        <body name="{side}_shank" pos="0 0 {-r.L2_m}">
          <joint name="{side}_knee" type="hinge" axis="0 -1 0"/>
          {_point(r.ankle_mass_kg, -r.L1_m)}
          <geom name="{side}_shank_g" type="capsule" fromto="0 0 0 0 0 {-r.L1_m}" size="0.016"
                rgba="0.35 0.55 0.85 1" class="body"/>
          <body name="{side}_foot" pos="0 0 {-r.L1_m}">
            <joint name="{side}_ankle" type="hinge" axis="0 -1 0"/>
            {_point(r.sole_mass_kg, -L0)}
            <geom name="{side}_foot_link" type="capsule" fromto="0 0 0 0 0 {-L0 + 0.012}"
                  size="0.012" rgba="0.35 0.55 0.85 1" contype="0" conaffinity="0"/>
            <geom name="{side}_sole" type="box" class="foot"
                  pos="{sole_cx} 0 {-L0 + SOLE_HALF_THICKNESS_M}"
                  size="{sole_hx} 0.035 {SOLE_HALF_THICKNESS_M}"/>
            <site name="{side}_sole_pt" pos="0 0 {-L0}" size="0.006" rgba="1 1 0 1"/>
            <site name="{side}_toe_pt" pos="{toe} 0 {-L0}" size="0.004" rgba="1 0 0 1"/>
            <site name="{side}_heel_pt" pos="{-heel} 0 {-L0}" size="0.004" rgba="0 1 0 1"/>
            <site name="{side}_toe" type="box" pos="{toe - 0.015} 0 {-L0}"
                  size="0.02 0.05 0.015" rgba="1 0.3 0.3 0.3"/>
            <site name="{side}_heel" type="box" pos="{-heel + 0.015} 0 {-L0}"
                  size="0.02 0.05 0.015" rgba="0.3 1 0.3 0.3"/>
          </body>
        </body>
      </body>""")
    grounds = "\n".join(
        f'    <body name="ground_{i}" pos="0 0 {-10 - i}"><geom name="ground_{i}" type="box" '
        f'size="1 {GROUND_HALF_WIDTH_M} {GROUND_THICKNESS_M / 2}" material="ground" '
        f'class="ground"/></body>'
        for i in range(N_GROUND)
    )
    actuators = "\n".join(
        f'    <motor name="{j}_motor" joint="{j}" gear="1" ctrllimited="true" '
        f'ctrlrange="{-limits[j[2:]]} {limits[j[2:]]}"/>'
        for j in JOINTS
    )
    sensors = "\n".join(
        [f'    <jointpos name="{j}_pos" joint="{j}"/>' for j in JOINTS]
        + [f'    <jointvel name="{j}_vel" joint="{j}"/>' for j in JOINTS]
        + [f'    <touch name="{t}_touch" site="{t}"/>' for t in TOUCH]
        # ground truth for fall detection, not a sensor of the robot's: how many contacts each
        # body other than the feet has (the controller reads only the first 16 entries)
        + [f'    <contact name="{b}_contacts" body1="{b}" data="found" num="1"/>'
           for b in BODY_CONTACT]
    )
    # the payload body is always there (mass set at run time by Plant.set_payload)
    payload_body = f'<body name="payload" pos="0 0 0">{_point(payload_kg, PAYLOAD_Z_M)}</body>'
    return f"""<mujoco model="biped_slope">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{params.sim.dt_s}" integrator="implicitfast" cone="elliptic"/>
  <size memory="{arena}"/>
  <visual><global offwidth="960" offheight="540"/></visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.55 0.52 0.45" rgb2="0.45 0.42 0.36"
             width="64" height="64"/>
    <material name="ground" texture="grid" texrepeat="8 2" texuniform="true"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.8 0.9 1" rgb2="1 1 1"
             width="32" height="32"/>
  </asset>
  <default>
    <joint armature="{r.armature_kgm2}" damping="{r.joint_damping_nms}"/>
    <default class="body"><geom contype="1" conaffinity="0" condim="3"
                                friction="{r.friction}"/></default>
    <default class="foot"><geom contype="1" conaffinity="0" condim="3" friction="{r.friction}"
                                rgba="0.2 0.2 0.25 1"/></default>
    <default class="ground"><geom contype="0" conaffinity="1" condim="3" friction="{r.friction}"
                                  solref="0.002 1"/></default>
  </default>
  <worldbody>
    <light name="sun" directional="true" pos="0 -1 3" dir="0 1 -3"/>
{grounds}
    <body name="torso" pos="0 0 0">
      <joint name="root_x" type="slide" axis="1 0 0" armature="0" damping="0"/>
      <joint name="root_z" type="slide" axis="0 0 1" armature="0" damping="0"/>
      <joint name="root_pitch" type="hinge" axis="0 -1 0" armature="0" damping="0"/>
      {_point(r.hip_mass_kg, 0.0)}
      <geom name="pelvis_g" type="capsule" fromto="0 0.07 0 0 -0.07 0" size="0.03"
            rgba="0.8 0.8 0.85 1" class="body"/>
      <geom name="torso_g" type="capsule" fromto="0 0 0 0 0 {r.L3_m}" size="0.025"
            rgba="0.8 0.8 0.85 1" class="body"/>
      <body name="torso_top" pos="0 0 {r.L3_m}">
        {_point(r.torso_mass_kg, 0.0)}
        <geom name="head_g" type="sphere" size="0.035" rgba="0.9 0.6 0.3 1" class="body"/>
      </body>
      {payload_body}
{''.join(legs)}
    </body>
  </worldbody>
  <actuator>
{actuators}
  </actuator>
  <sensor>
{sensors}
  </sensor>
</mujoco>
"""


def standing_posture(params: Params, rear_m: float) -> tuple[np.ndarray, float, float]:
    """Joint angles (physical order) for double stance on flat ground.

    The right foot's sole point is at x = 0, the left one at ``-rear_m``; the hip stands over
    the midpoint at ``gait.hip_height_m``, torso upright, soles level, knees bent forward.
    Returns (joint angles, hip x, hip z).
    """
    r, g = params.robot, params.gait
    hip = np.array([-0.5 * rear_m, g.hip_height_m])
    q = np.zeros(6)
    for leg, x in ((0, -rear_m), (1, 0.0)):
        ankle = np.array([x, r.L0_m])
        d_vec = hip - ankle
        d = float(np.hypot(*d_vec))
        beta = math.acos((r.L1_m**2 + d**2 - r.L2_m**2) / (2 * r.L1_m * d))
        phi_shank_up = math.atan2(d_vec[1], d_vec[0]) - beta  # ankle -> knee, knee forward
        knee = ankle + r.L1_m * np.array([math.cos(phi_shank_up), math.sin(phi_shank_up)])
        phi_thigh_up = math.atan2(*(hip - knee)[::-1])  # knee -> hip
        phi_thigh = phi_thigh_up - math.pi  # hip -> knee
        phi_shank = phi_shank_up - math.pi  # knee -> ankle
        q[3 * leg + 0] = phi_thigh - (0.5 * math.pi - math.pi)  # hip: thigh rel. to -torso
        q[3 * leg + 1] = phi_shank - phi_thigh  # knee
        q[3 * leg + 2] = -0.5 * math.pi - phi_shank  # ankle: foot link straight down
    q = (q + math.pi) % (2 * math.pi) - math.pi
    return q, float(hip[0]), float(hip[1])


class Plant:
    """MuJoCo model + data of the robot, with sensor reads and torque application."""

    def __init__(self, params: Params, terrain: Terrain | None = None,
                 payload_kg: float = 0.0, arena: str = ARENA) -> None:
        if payload_kg < 0 or not math.isfinite(payload_kg):
            raise ValueError(f"payload_kg = {payload_kg}: must be a finite number >= 0")
        self.params = params
        self.xml = build_xml(params, payload_kg, arena)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        self._attach()
        self._mu = float(self.model.geom_friction[self._sole_geoms[0], 0])
        self._patch: tuple[float, float, float] | None = None
        self._box_x: list[tuple[float, float]] = []  # x extent [m] of each ground box in use
        self.terrain = Terrain([])
        self.set_terrain(terrain if terrain is not None else Terrain([]))

    def _attach(self) -> None:
        """Everything derived from ``model`` and ``data``: ids, sensor views, the step (a copy
        carries none of it: ``__getstate__`` leaves out what this sets, and it is set anew)."""
        before = set(self.__dict__)
        m = self.model
        self.dt = m.opt.timestep
        self._ground_ids = [m.geom(f"ground_{i}").id for i in range(N_GROUND)]
        self._ground_bodies = [m.body(f"ground_{i}").id for i in range(N_GROUND)]
        self.jnt_qadr = np.array([m.jnt_qposadr[m.joint(j).id] for j in JOINTS])
        self.jnt_vadr = np.array([m.jnt_dofadr[m.joint(j).id] for j in JOINTS])
        self.foot_geoms = frozenset(m.geom(f"{s}_sole").id for s in "LR")
        self.torso_id = m.body("torso").id
        self.robot_geoms = frozenset(
            i for i in range(m.ngeom) if m.body_rootid[m.geom_bodyid[i]] == self.torso_id
        )
        self.sole_site = {s: m.site(f"{s}_sole_pt").id for s in "LR"}
        self._foot_body = {s: m.body(f"{s}_foot").id for s in "LR"}
        self._root_x, self._root_z, self._root_pitch = (
            int(m.jnt_qposadr[m.joint(j).id]) for j in ("root_x", "root_z", "root_pitch"))
        sd = self.data.sensordata
        self.q = sd[0:6]  # views into sensordata: joint angles [rad]
        self.qd = sd[6:12]  # joint velocities [rad/s]
        self.touch = sd[12:16]  # normal forces at L toe, L heel, R toe, R heel [N]
        self.body_contacts = sd[16:16 + len(BODY_CONTACT)]  # ground truth: contacts per body
        self.warning_counters = self.data.warning.number  # a live view of MuJoCo's counters
        self.ctrl = self.data.ctrl  # the motors' torque inputs (physical order) [N·m]
        # one physics step with the torques already in ``ctrl`` (a C-level call, no wrapper)
        self.advance = functools.partial(mujoco.mj_step, self.model, self.data)
        self._robot_geom_mask = np.zeros(m.ngeom, dtype=bool)  # robot geoms other than soles
        self._robot_geom_mask[sorted(self.robot_geoms - self.foot_geoms)] = True
        self._payload_id = m.body("payload").id
        self._scratch = mujoco.MjData(m)
        self._sole_geoms = [m.geom(f"{s}_sole").id for s in "LR"]
        if not hasattr(self, "_derived"):  # the first call: what it set is what is derived
            self._derived = frozenset(set(self.__dict__) - before) | {"_derived"}

    # --- copies: the model and data whole (MuJoCo copies them), everything else derived ------
    def __getstate__(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k not in self._derived}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._attach()  # the views into the copied data, not into the original's

    # --- task conditions (changed between episodes, no recompilation) -------------------------
    def set_payload(self, kg: float) -> None:
        """A point mass [kg] on the torso, half-way up (plant only: the controller is not told).

        Between episodes or mid-course alike: the state of the running episode is kept."""
        if not (math.isfinite(kg) and 0.0 <= kg <= 50.0):
            raise ValueError(f"payload_kg = {kg}: must be a number in [0, 50] kg")
        self.model.body_mass[self._payload_id] = kg
        # mj_setConst works in the data it is given (it poses the robot at qpos0): a scratch
        # MjData keeps a running episode's state, so a load can be picked up mid-course
        mujoco.mj_setConst(self.model, self._scratch)

    @property
    def payload_kg(self) -> float:
        """The torso payload now [kg] (ground truth: ``set_payload``'s last value)."""
        return float(self.model.body_mass[self._payload_id])

    def set_friction(self, mu: float,
                     patch: tuple[float, float, float] | None = None) -> None:
        """Sliding friction of feet and ground, and optionally a patch of other friction.

        ``patch = (start_m, end_m, mu_patch)``: the ground from ``start_m`` to ``end_m``
        (horizontal x [m], in front of the robot's start) has ``mu_patch`` instead.
        """
        if not (math.isfinite(mu) and mu > 0):
            raise ValueError(f"friction = {mu}: must be a number > 0")
        if patch is not None:
            x0, x1, mu_p = (float(v) for v in patch)
            if not (math.isfinite(mu_p) and mu_p > 0):
                raise ValueError(f"patch friction = {mu_p}: must be a number > 0")
            if not (MIN_START_M <= x0 < x1 <= COURSE_END_M):
                raise ValueError(f"friction patch from {x0} m to {x1} m: must satisfy "
                                 f"{MIN_START_M} <= start < end <= {COURSE_END_M}")
            patch = (x0, x1, mu_p)
        old = self._mu, self._patch
        self._mu, self._patch = float(mu), patch
        if patch == old[1]:
            self._apply_friction()
            return
        try:
            self.set_terrain(self.terrain)  # the patch's edges cut the ground boxes
        except ValueError:
            self._mu, self._patch = old
            raise

    def friction_at(self, x: float) -> float:
        """Ground truth: the friction coefficient of the ground at horizontal ``x`` [m]."""
        p = self._patch
        return p[2] if p is not None and p[0] <= x < p[1] else self._mu

    def _apply_friction(self) -> None:
        f = self.model.geom_friction
        for gid, (x0, x1) in zip(self._ground_ids, self._box_x, strict=False):
            f[gid, 0] = self.friction_at(0.5 * (x0 + x1))
        f[self._sole_geoms, 0] = self._mu if self._patch is None else 0.0

    # --- terrain ----------------------------------------------------------------------------
    def set_terrain(self, terrain: Terrain) -> None:
        """Move the pre-allocated ground boxes onto ``terrain`` (no recompilation).

        Each box is the only geom of a static body: the body is moved, and the geom's size
        with its bounding volumes (``geom_rbound``, ``geom_aabb`` and the body's BVH node,
        which MuJoCo's midphase reads) are resized together.
        """
        if not isinstance(terrain, Terrain):
            terrain = Terrain(terrain)
        m = self.model
        cuts = self._patch[:2] if self._patch is not None else ()
        boxes = terrain.boxes(GROUND_THICKNESS_M, cuts)
        if len(boxes) > N_GROUND:
            raise ValueError(f"terrain {terrain!r} with a friction patch from {cuts[0]} m to "
                             f"{cuts[1]} m needs {len(boxes)} ground boxes: at most {N_GROUND}")
        self._box_x = []
        for i, (gid, bid) in enumerate(zip(self._ground_ids, self._ground_bodies, strict=True)):
            if i < len(boxes):
                cx, cz, half, a = boxes[i]
                mid = cx - math.sin(a) * GROUND_THICKNESS_M / 2  # the top face's middle, in x
                self._box_x.append((mid - half * math.cos(a), mid + half * math.cos(a)))
                size = (half, GROUND_HALF_WIDTH_M, GROUND_THICKNESS_M / 2)
                pos = (cx, 0.0, cz)
                # rotation about +y by -a tilts the box's +x axis up by a (uphill positive)
                quat = (math.cos(-a / 2), 0.0, math.sin(-a / 2), 0.0)
            else:  # unused: parked far below the course
                size = (1.0, GROUND_HALF_WIDTH_M, GROUND_THICKNESS_M / 2)
                pos, quat = (0.0, 0.0, -10.0 - i), (1.0, 0.0, 0.0, 0.0)
            m.body_pos[bid] = pos
            m.body_quat[bid] = quat
            m.geom_size[gid] = size
            m.geom_rbound[gid] = float(np.linalg.norm(size))
            m.geom_aabb[gid] = (0.0, 0.0, 0.0, *size)
            m.bvh_aabb[m.body_bvhadr[bid]] = (0.0, 0.0, 0.0, *size)
        self.terrain = terrain
        self._apply_friction()

    # --- state ------------------------------------------------------------------------------
    def reset(self, rear_m: float | None = None) -> None:
        """Double stance on the flat start: right sole point at x = 0, left one behind."""
        g = self.params.gait
        rear = 0.5 * g.D_m if rear_m is None else rear_m
        q, hx, hz = standing_posture(self.params, rear)
        d = self.data
        mujoco.mj_resetData(self.model, d)
        d.qpos[0], d.qpos[1], d.qpos[2] = hx, hz + 1e-4, 0.0
        d.qpos[self.jnt_qadr] = q
        mujoco.mj_forward(self.model, d)

    @property
    def time(self) -> float:
        return float(self.data.time)

    # --- ground truth (never given to the controller) ---------------------------------------
    def hip_x_m(self) -> float:
        """World x of the hip (the floating base) [m]."""
        return float(self.data.qpos[self._root_x])

    def hip_z_m(self) -> float:
        """World height of the hip [m]."""
        return float(self.data.qpos[self._root_z])

    def torso_pitch_rad(self) -> float:
        """The torso's true pitch from upright [rad] (positive leaning back)."""
        return float(self.data.qpos[self._root_pitch])

    def foot_pitch_rad(self, side: str) -> float:
        """The inclination of a foot's sole, "L" or "R" [rad] (positive toe up)."""
        R = self.data.xmat[self._foot_body[side]].reshape(3, 3)
        return math.atan2(R[2, 0], R[0, 0])

    def sole_point(self, side: str) -> tuple[float, float]:
        p = self.data.site_xpos[self.sole_site[side]]
        return float(p[0]), float(p[2])

    def non_foot_ground_contact(self) -> bool:
        """True when any robot geom other than a sole touches the ground (the contact
        sensors of ``BODY_CONTACT``, computed with the contacts of the last step)."""
        return bool(self.body_contacts.any())

    def non_foot_ground_contact_from_contacts(self) -> bool:
        """The same, read from MuJoCo's contact list (what the sensors must agree with)."""
        d = self.data
        if d.ncon == 0:
            return False
        return bool(self._robot_geom_mask[d.contact.geom[: d.ncon]].any())

    BAD_WARNINGS = [int(w) for w in (mujoco.mjtWarning.mjWARN_BADQACC,
                                     mujoco.mjtWarning.mjWARN_BADQPOS,
                                     mujoco.mjtWarning.mjWARN_BADQVEL)]

    def is_unstable(self) -> bool:
        """Non-finite state, or MuJoCo's own bad qacc/qpos/qvel warnings (it resets the state
        to qpos0 when it sees them, which would otherwise look like a teleport)."""
        d = self.data
        return bool(self.warning_counters[self.BAD_WARNINGS].any()
                    or not math.isfinite(float(d.qpos.sum() + d.qvel.sum())))
