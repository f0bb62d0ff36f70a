"""The control loop over a batch of ticks in compiled code, with MuJoCo's errors as exceptions.

``Simulation.run`` steps the walking robot through ``FastLoop``: one call into C
(``_fastloop.c``) runs a batch of ticks, each the compiled controller (``tick_cfunc``, a numba
cfunc around ``gait.gait_tick``) followed by ``mj_step``, with no Python between them. It gives
the same torques, to the last bit, as the tick-by-tick loop (``Simulation.tick``), and raises
``SimulationError`` with MuJoCo's own message where MuJoCo reports an error (the C loop catches
it with a thread-local log handler instead of letting MuJoCo exit or unwind through compiled
frames). Warnings are counted, not written to ``MUJOCO_LOG.TXT``.

``available()`` says whether the C loop was built (``pip install`` builds it; without a C
compiler the package installs without it and ``Simulation`` steps tick by tick).
"""

from __future__ import annotations

import ctypes
import functools
import os

import numpy as np

__all__ = ["FastLoop", "SimulationError", "LayoutMismatch", "available", "tick_cfunc",
           "unavailable_reason"]


class SimulationError(RuntimeError):
    """MuJoCo reported an error while stepping (its message is the exception's)."""


class _Ctx(ctypes.Structure):
    _fields_ = [("set_handler", ctypes.c_void_p), ("step", ctypes.c_void_p),
                ("model", ctypes.c_void_p), ("data", ctypes.c_void_p),
                ("tick", ctypes.c_void_p), ("t", ctypes.c_double), ("dt", ctypes.c_double),
                ("sensordata", ctypes.c_void_p), ("ws", ctypes.c_void_p),
                ("n_ws", ctypes.c_int64), ("perm", ctypes.c_void_p), ("ctrl", ctypes.c_void_p),
                ("tau_log", ctypes.c_void_p), ("landed", ctypes.c_int32),
                ("warnings", ctypes.c_int32), ("fallen", ctypes.c_int32),
                ("check_every", ctypes.c_int32),
                ("qpos", ctypes.c_void_p), ("nq", ctypes.c_int32),
                ("qvel", ctypes.c_void_p), ("nv", ctypes.c_int32),
                ("bad_warnings", ctypes.c_void_p * 3),
                ("body_contacts", ctypes.c_void_p), ("n_body_contacts", ctypes.c_int32),
                ("ground_x", ctypes.c_void_p), ("ground_h", ctypes.c_void_p),
                ("ground_tan", ctypes.c_void_p), ("n_ground", ctypes.c_int32),
                ("fall_hip_height", ctypes.c_double), ("fall_tilt", ctypes.c_double),
                ("error", ctypes.c_char * 1024), ("warning", ctypes.c_char * 1024)]


# simulation.Simulation.check_fall's reasons, by the C loop's codes
FALL_REASONS = {1: "simulation unstable", 2: "hip too low", 3: "torso tilted",
                4: "body touched the ground"}


class LayoutMismatch(RuntimeError):
    """The built C loop's struct is not ``_Ctx`` (a stale build of another version)."""


def _check_layout(lib) -> None:
    """``_Ctx`` against the C struct: its size and every field's offset (``bse_layout``)."""
    n = len(_Ctx._fields_) + 1
    out = (ctypes.c_int64 * n)()
    lib.bse_layout.restype = ctypes.c_int64
    lib.bse_layout.argtypes = [ctypes.POINTER(ctypes.c_int64), ctypes.c_int64]
    got = list(out[: lib.bse_layout(out, n)])
    want = [ctypes.sizeof(_Ctx)] + [getattr(_Ctx, name).offset for name, _ in _Ctx._fields_]
    if got != want:
        raise LayoutMismatch(f"the built C loop's struct (size and offsets {got}) is not "
                             f"fastloop._Ctx ({want}): rebuild it (pip install -e .)")


def _built_library() -> str | None:
    """The path of the built C loop: beside this module, or, where a checkout shadows a
    non-editable install, in the installed distribution's files."""
    try:
        from . import _fastloop

        return _fastloop.__file__
    except ImportError:
        pass
    try:
        from importlib.metadata import PackageNotFoundError, distribution

        files = distribution("biped-slope-env").files or []
    except PackageNotFoundError:
        return None
    for f in files:
        if f.parent.name == "biped_slope_env" and f.name.startswith("_fastloop."):
            path = f.locate()
            if os.path.exists(path):
                return str(path)
    return None


# why the C loop is not in use ("" while it is, or before ``_library`` has been asked)
unavailable_reason = ""


@functools.cache
def _library():
    """(bse_run, the MuJoCo functions' addresses), or None without a usable C loop (the reason
    in ``unavailable_reason``)."""
    global unavailable_reason
    path = _built_library()
    if path is None:
        unavailable_reason = "it is not built (install with a C compiler)"
        return None
    import mujoco

    lib = ctypes.CDLL(path)
    _check_layout(lib)  # a mismatch is an error, never a silent wrong read
    run = lib.bse_run
    run.restype = ctypes.c_int32
    run.argtypes = [ctypes.POINTER(_Ctx), ctypes.c_int32, ctypes.c_int32]
    folder = os.path.dirname(mujoco.__file__)
    name = next(f for f in sorted(os.listdir(folder)) if f.startswith("libmujoco.so")
                or f.startswith("libmujoco.") and f.endswith(".dylib"))
    mj = ctypes.CDLL(os.path.join(folder, name))  # the library the bindings loaded
    # MuJoCo's thread-local log handler is a private symbol (tests/test_fastloop.py checks it
    # in the pinned versions): without it the loop cannot catch MuJoCo's errors, so it is not used
    handler = getattr(mj, PRIVATE_LOG_HANDLER, None)
    if handler is None:
        unavailable_reason = (f"MuJoCo {mujoco.__version__} has no {PRIVATE_LOG_HANDLER}, which "
                              "the loop needs to catch MuJoCo's errors")
        return None
    addr = lambda f: ctypes.cast(f, ctypes.c_void_p).value  # noqa: E731
    lib.bse_fall_check.restype = ctypes.c_int32
    lib.bse_fall_check.argtypes = [ctypes.POINTER(_Ctx)]
    return run, addr(handler), addr(mj.mj_step), lib.bse_fall_check


PRIVATE_LOG_HANDLER = "_mjPRIVATE_setTlsLogHandler"


def available() -> bool:
    """Whether the C loop is built and usable (if not, ``unavailable_reason`` says why)."""
    return _library() is not None


@functools.cache
def tick_cfunc():
    """``gait.gait_tick`` as a C function of raw pointers (compiled once, then cached)."""
    from numba import carray, cfunc, types

    from .controller.gait import gait_tick

    f64p, i64p = types.CPointer(types.float64), types.CPointer(types.int64)
    sig = types.int32(types.float64, f64p, f64p, f64p, f64p, types.int64, i64p, f64p)

    @cfunc(sig, cache=True)
    def tick(t, q, qd, touch, ws, n_ws, perm, out):
        landed = gait_tick(t, carray(q, 6), carray(qd, 6), carray(touch, 4), carray(ws, n_ws),
                           carray(perm, (2, 6)), carray(out, 6))
        return 1 if landed else 0

    return tick


class FastLoop:
    """The C loop bound to one plant (and rebound to its walker and ground as they change)."""

    def __init__(self, plant, fall_hip_height_m: float, fall_tilt_rad: float) -> None:
        run, set_handler, step, self._fall_check = _library()
        self._run = run
        self.plant = plant
        d = plant.data
        c = self._ctx = _Ctx()
        c.set_handler, c.step = set_handler, step
        c.model, c.data = plant.model._address, d._address
        c.tick = tick_cfunc().address
        c.dt = float(plant.model.opt.timestep)
        c.sensordata = d.sensordata.ctypes.data
        c.ctrl = d.ctrl.ctypes.data
        self._qpos, self._qvel = d.qpos, d.qvel  # views: they keep the addresses alive
        c.qpos, c.nq = d.qpos.ctypes.data, d.qpos.size
        c.qvel, c.nv = d.qvel.ctypes.data, d.qvel.size
        counters = plant.warning_counters
        for i, w in enumerate(plant.BAD_WARNINGS):
            c.bad_warnings[i] = counters.ctypes.data + w * counters.strides[0]
        c.body_contacts = plant.body_contacts.ctypes.data
        c.n_body_contacts = plant.body_contacts.size
        c.fall_hip_height, c.fall_tilt = fall_hip_height_m, fall_tilt_rad
        self._ref = ctypes.byref(c)
        self._walker = self._terrain = None

    def _bind(self, walker, terrain) -> None:
        from .controller.kinematics import PERM

        c = self._ctx
        if walker is not self._walker:
            c.ws, c.n_ws = walker._ws.ctypes.data, walker._ws.size
            c.perm = PERM.ctypes.data
            self._walker = walker
        if terrain is not self._terrain:
            self._ground = [np.asarray(v, dtype=np.float64) for v in terrain.height_table()]
            c.ground_x, c.ground_h, c.ground_tan = (a.ctypes.data for a in self._ground)
            c.n_ground = self._ground[0].size
            self._terrain = terrain

    def run(self, walker, t: float, done: int, n: int, check_every: int,
            tau_log: np.ndarray | None = None):
        """Ticks ``done + 1`` to ``n`` of a run from time ``t``, the fall checks every
        ``check_every`` ticks of the run and at its last, stopping after a landing or at a
        fall: (ticks run, the time after them, a landing?, the fall's reason or "").
        ``tau_log`` (at least the ticks left x 6) gets each tick's torques."""
        self._bind(walker, self.plant.terrain)
        c = self._ctx
        c.t, c.check_every = t, check_every
        c.tau_log = None if tau_log is None else tau_log.ctypes.data
        k = self._run(self._ref, done, n)
        if k < 0:
            raise SimulationError(f"MuJoCo: {c.error.decode(errors='replace').strip()}")
        return k, c.t, bool(c.landed), FALL_REASONS.get(c.fallen, "")

    def fall_reason(self, walker) -> str:
        """The C loop's fall checks on the plant's state as it is (its reason, or "")."""
        self._bind(walker, self.plant.terrain)
        return FALL_REASONS.get(self._fall_check(self._ref), "")

    @property
    def last_warning(self) -> str:
        return self._ctx.warning.decode(errors="replace").strip()
