"""Headless mp4 of a PyBullet run: TinyRenderer camera images every Nth tick, ffmpeg encoding.

imageio-ffmpeg is an optional dependency (``pip install -e '.[video]'``); asking for a video
without it is a clear one-line error before the simulation starts.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nwn_dsl.errors import CircuitError, Location

__all__ = ["FPS", "VideoRecorder", "require_ffmpeg"]

WIDTH, HEIGHT = 640, 360
FPS = 25


def require_ffmpeg():
    """The ``imageio_ffmpeg`` module.

    Returns
    -------
    module

    Raises
    ------
    CircuitError
        It is not installed; the message says ``pip install 'nwn-toolkit[video]'``.
    """
    try:
        import imageio_ffmpeg
    except ImportError:
        raise CircuitError("--video needs imageio-ffmpeg: pip install 'nwn-toolkit[video]'",
                           Location("nwn run")) from None
    return imageio_ffmpeg


class VideoRecorder:
    """A per-tick hook that renders one frame every few ticks into an MP4; the camera follows the body.

    Parameters
    ----------
    body : PyBulletHector
        A PyBullet body (its client renders the frames).
    path : str or pathlib.Path
        The MP4 file.
    fps : int, optional
        Frames per simulated second.

    Raises
    ------
    CircuitError
        ffmpeg is not installed, or the body has no PyBullet client.
    """

    def __init__(self, body, path: str | Path, fps: int = FPS) -> None:
        from simulate.bodies.pybullet_module import pybullet as p

        ffmpeg = require_ffmpeg()
        if not hasattr(body, "_client"):
            raise CircuitError("--video needs the PyBullet body (--body hector)", Location("nwn run"))
        self._p = p
        self.body = body
        self.every = max(1, round(1.0 / (fps * body.control_dt)))
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._writer = ffmpeg.write_frames(str(self.path), (WIDTH, HEIGHT), fps=fps, macro_block_size=8,
                                           quality=7)
        self._writer.send(None)

    def __call__(self, tick: int) -> None:
        if tick % self.every:
            return
        p = self._p
        client = self.body._client
        pos, _ = p.getBasePositionAndOrientation(self.body._body.body_id, physicsClientId=client)
        view = p.computeViewMatrixFromYawPitchRoll(pos, 1.4, 30.0, -25.0, 0.0, 2, physicsClientId=client)
        proj = p.computeProjectionMatrixFOV(50.0, WIDTH / HEIGHT, 0.05, 20.0, physicsClientId=client)
        _, _, rgba, _, _ = p.getCameraImage(WIDTH, HEIGHT, view, proj, renderer=p.ER_TINY_RENDERER,
                                            physicsClientId=client)
        frame = np.asarray(rgba, dtype=np.uint8).reshape(HEIGHT, WIDTH, 4)[:, :, :3]
        self._writer.send(np.ascontiguousarray(frame))

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None
