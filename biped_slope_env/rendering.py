"""Pictures of the plant: an off-screen renderer and a passive viewer, with a camera that follows
the hip and keeps the slope ahead in view. Ground truth, for people only: nothing here reaches
the controller or the policy."""

from __future__ import annotations

import os
import warnings

__all__ = ["Renderer", "has_display"]


def has_display() -> bool:
    """Whether a window can be opened (an X or Wayland display is set)."""
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _follow(cam, plant) -> None:
    """A side camera that follows the hip, the slope ahead in view."""
    qp = plant.data.qpos
    cam.lookat[:] = (qp[0] + 0.25, 0.0, plant.terrain.height(qp[0] + 0.25) + 0.2)
    cam.distance = 1.6
    cam.azimuth = 90.0
    cam.elevation = -8.0


class Renderer:
    """``render()`` for one env: an RGB frame (``"rgb_array"``) or a viewer window (``"human"``)."""

    def __init__(self, mode: str, width: int, height: int) -> None:
        self.mode, self.width, self.height = mode, width, height
        self._renderer = self._viewer = self._cam = None

    def __getstate__(self) -> dict:  # a copy opens its own context or window when it renders
        return {"mode": self.mode, "width": self.width, "height": self.height}

    def __setstate__(self, state: dict) -> None:
        self.__init__(**state)

    def render(self, plant):
        import mujoco

        if self.mode == "human":
            if self._viewer is None:
                import mujoco.viewer

                if not has_display():
                    raise RuntimeError("render_mode='human' needs a display; headless, use "
                                       "render_mode='rgb_array' with MUJOCO_GL=egl")
                self._viewer = mujoco.viewer.launch_passive(plant.model, plant.data)
            _follow(self._viewer.cam, plant)
            self._viewer.sync()
            return None
        if self._renderer is None:
            self._renderer = _offscreen_renderer(plant.model, self.height, self.width)
            self._cam = mujoco.MjvCamera()
            self._cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        _follow(self._cam, plant)
        self._renderer.update_scene(plant.data, self._cam)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None


def _offscreen_renderer(model, height: int, width: int):
    """``mujoco.Renderer``, or a RuntimeError that says what to set when there is no OpenGL."""
    import mujoco

    try:
        with warnings.catch_warnings():  # GLFW's own warnings say the same, less usefully
            warnings.simplefilter("ignore")
            return mujoco.Renderer(model, height, width)
    except mujoco.FatalError as e:
        gl = os.environ.get("MUJOCO_GL")
        raise RuntimeError(
            f"render_mode='rgb_array' could not create an OpenGL context (MUJOCO_GL="
            f"{gl if gl else 'unset'}): on a machine without a display, set MUJOCO_GL=egl "
            f"(or MUJOCO_GL=osmesa) before Python starts; MuJoCo said: {e}") from None
