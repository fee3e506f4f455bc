"""The human's force on the stand-in's hand: the scenario's and the pushes received, in MuJoCo's xfrc_applied.

The scenario's interaction force plus its disturbance (the same systems as in Drake,
:class:`~safeadmit_drake.diagrams.sources.ForceSchedule`, at the driver's robot time) push the
hand's TCP, held over each 1 ms step, plus the latest force received as ``m`` little-endian
doubles (one per task axis) on a UDP port of the stand-in's address (a Meshcat push).
"""

import socket
import struct

import numpy as np

TCP_OFFSET = (0.0, 0.0, 0.1034)
"""The TCP (``fr3_hand_tcp``) in the hand's frame (m), as franky-sim's URDF places it."""


def _task_axes_matrix(axes):
    """``(3, m)``: the world direction of each task axis (the task frame is the world's, translated)."""
    unit = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
    return np.array([unit[axis] for axis in axes]).T


class HandForce:
    """The force on the hand of franky-sim's MuJoCo FR3 (see the module docstring).

    Parameters
    ----------
    scenario : Scenario
    model, data : mujoco.MjModel, mujoco.MjData
        franky-sim's MuJoCo model and data.
    hostname : str
        The address whose UDP port (:attr:`push_port`, chosen by the system) receives the pushes.
    """

    def __init__(self, scenario, model, data, hostname):
        import mujoco

        from safeadmit_drake.diagrams.sources import ForceSchedule

        self._data = data
        self._hand = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "robot0_hand")
        self._environment = ForceSchedule(scenario)
        self._axes = _task_axes_matrix(scenario.arm.task_axes)
        self._push = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._push.bind((hostname, 0))
        self._push.setblocking(False)
        self._pushed = np.zeros(len(scenario.desired_position))

    @property
    def push_port(self):
        return self._push.getsockname()[1]

    def _read_push(self):
        while True:
            try:
                packet = self._push.recv(64)
            except BlockingIOError:
                return
            if len(packet) == 8 * self._pushed.size:
                self._pushed = np.array(struct.unpack(f"<{self._pushed.size}d", packet))

    def apply(self, t):
        """The force at ``t`` on the TCP, as a force and moment about the hand's centre of mass."""
        self._read_push()
        force = self._axes @ (sum(self._environment.at(t)) + self._pushed)
        data = self._data
        rotation = data.xmat[self._hand].reshape(3, 3)
        tcp = data.xpos[self._hand] + rotation @ np.asarray(TCP_OFFSET)
        moment = np.cross(tcp - data.xipos[self._hand], force)
        data.xfrc_applied[self._hand, :3] = force
        data.xfrc_applied[self._hand, 3:] = moment

    def clear(self):
        self._data.xfrc_applied[self._hand, :] = 0.0

    def close(self):
        self._push.close()
