"""The FR3 driver's cycle, part by part: the diagram's cycle and the fast one on the same replayed packets.

Simulates ``fr3-box`` for ``--duration`` s in Drake, takes the arm's joints at every sample
``t_k = k × 1 ms`` as the robot's packets, and steps two controllers on them in one process,
in an order that alternates from packet to packet:

- **diagram**: :class:`~safeadmit_drake.diagrams.controller_only.ControllerLoop`, the
  controller diagram advanced by Drake's ``Simulator`` (the cycle before
  :class:`~safeadmit_drake.diagrams.controller_cycle.ControllerCycle`), timed by the
  Simulator's stages: the inputs set, ``AdvanceTo`` (the monitor's check), the logged
  signals evaluated, ``AdvancePendingEvents`` (observer, controller, limiter), the
  actuation evaluated;
- **fast**: :class:`ControllerCycle`, timed by its parts: ``model`` (the controller's model
  of the arm at the packet, shared by every part), ``monitor``, ``log``, ``observer``,
  ``controller``, ``limiter``.

Both also time ``read`` (the packet's joints into arrays), ``gravity`` (``τ̄ − g(q)``, the
command a Franka arm adds its gravity to) and ``write`` (the command into libfranka's
``Torques``; the socket's write is the stand-in's, below). ``cycle`` is the whole, from the
packet to the ``Torques``. Every figure is µs: median / p99 / p99.9 / max over the packets
after the first 10. The cyclic garbage collector is held off as in a drive. Beside them, the
sampled update's figures as ``safeadmit run`` times them in the Drake run, and the largest
difference of the two controllers' torques.

``--stand-in MODE`` drives ``fr3-box`` on the FR3 stand-in as well (``lockstep``, or
``realtime``: the stand-in's clock at 1 kHz of wall time) for ``--duration`` s and prints
the driver's cycle figures from its ``summary.json`` entry.

``--paced`` sends a packet every millisecond of wall time (the cycles then sleep between
packets, as a driver's), ``--fifo`` runs the replay at ``SCHED_FIFO``'s highest priority, as
libfranka runs the driver's thread (a busy replay at that priority would meet the kernel's
real-time throttling: pace it).

Usage: python benchmarks/bench_cycle.py [--duration 30] [--stand-in lockstep|realtime] [--paced] [--fifo]
"""

import argparse
import gc
import os
import tempfile
import time

import numpy as np

from safeadmit_drake.diagrams.controller_cycle import ControllerCycle
from safeadmit_drake.diagrams.controller_only import ControllerLoop, build_controller_diagram
from safeadmit_drake.drivers.real_time import scheduling_kept
from safeadmit_drake.scenario.load import dump_scenario, load_scenario
from safeadmit_drake.simulation.simulate import simulate

DIAGRAM_PARTS = ("read", "inputs", "advance_to", "log", "pending_events", "actuation", "gravity", "write")
FAST_PARTS = ("read", "model", "monitor", "log", "observer", "controller", "limiter", "gravity", "write")


def packets(scenario):
    """``(t_k, q_k, v_k, run)`` of a Drake run of ``scenario``: its state at every sample."""
    run = simulate(scenario)
    period = scenario.control.period
    k = np.rint(run.step_time / period)
    on = np.abs(run.step_time - k * period) < 1e-9
    _, first = np.unique(k[on], return_index=True)
    x = run.step_signals["plant_state"][on][first]
    n = x.shape[1] // 2
    return k[on][first] * period, x[:, :n], x[:, n:], run


def diagram_cycle(loop, t, q, v, clock, torques):
    """One cycle of ``loop`` (the Simulator's), timed by stage: ``(times ns, command)``."""
    marks = [clock()]
    q, v = np.asarray(q), np.asarray(v)
    marks.append(clock())
    loop.set_inputs(q, v)
    marks.append(clock())
    loop.advance(t)
    marks.append(clock())
    loop.record()
    marks.append(clock())
    loop.update()
    marks.append(clock())
    tau = loop.actuation()
    marks.append(clock())
    command = tau - loop.gravity(q)
    marks.append(clock())
    torques(command.tolist())
    marks.append(clock())
    return np.diff(marks), tau


def fast_cycle(cycle, t, q, v, clock, torques):
    """One :class:`ControllerCycle` cycle, timed by part: ``(times ns, command)``."""
    marks = [clock()]
    q, v = np.asarray(q), np.asarray(v)
    marks.append(clock())
    cycle.measure(t, q, v)
    marks.append(clock())
    cycle.check(t, q)
    marks.append(clock())
    cycle.record()
    marks.append(clock())
    cycle.estimate(t)
    marks.append(clock())
    cycle.sample(t)
    marks.append(clock())
    tau = cycle.limit()
    marks.append(clock())
    command = tau - cycle.gravity_torque
    marks.append(clock())
    torques(command.tolist())
    marks.append(clock())
    return np.diff(marks), tau


def figures(nanoseconds):
    """``median / p99 / p99.9 / max`` in µs."""
    us = np.asarray(nanoseconds) / 1e3
    return "{:7.1f} {:7.1f} {:7.1f} {:8.1f}".format(
        np.median(us), np.percentile(us, 99), np.percentile(us, 99.9), np.max(us)
    )


def replay(scenario, times, positions, velocities, torques, paced=False):
    """Both cycles on the packets; ``(diagram parts, fast parts, largest torque difference)``.

    ``paced``: a packet every millisecond of wall time, as from the robot (the two cycles of a
    packet, then a sleep to the next millisecond).
    """
    loop = ControllerLoop(build_controller_diagram(scenario))
    cycle = ControllerCycle(build_controller_diagram(scenario), times.size)
    clock = time.perf_counter_ns
    slow = np.empty((times.size, len(DIAGRAM_PARTS)), dtype=np.int64)
    fast = np.empty((times.size, len(FAST_PARTS)), dtype=np.int64)
    largest = 0.0
    enabled = gc.isenabled()
    gc.freeze()
    gc.disable()
    try:
        due = time.perf_counter()
        for k, (t, q, v) in enumerate(zip(times, positions.tolist(), velocities.tolist(), strict=True)):
            if paced:
                due += 1e-3
                time.sleep(max(due - time.perf_counter(), 0.0))
            if k % 2:
                fast[k], b = fast_cycle(cycle, t, q, v, clock, torques)
                slow[k], a = diagram_cycle(loop, t, q, v, clock, torques)
            else:
                slow[k], a = diagram_cycle(loop, t, q, v, clock, torques)
                fast[k], b = fast_cycle(cycle, t, q, v, clock, torques)
            largest = max(largest, float(np.max(np.abs(a - b))))
    finally:
        gc.unfreeze()
        if enabled:
            gc.enable()
    return slow[10:], fast[10:], largest


def print_parts(name, parts, values):
    print(f"{name}:")
    for index, part in enumerate(parts):
        print(f"  {part:15s} {figures(values[:, index])}")
    print(f"  {'cycle':15s} {figures(values.sum(axis=1))}")


def drive(scenario_name, duration, mode):
    """``fr3-box`` driven on the stand-in; its summary's driver figures."""
    from safeadmit_drake.drivers.franka import FrankaDriver
    from safeadmit_drake.drivers.stand_in import StandIn
    from safeadmit_drake.simulation.metrics import summarize

    robot = load_scenario(scenario_name, overrides=["driver=!FrankaArm {}"], duration=duration)
    driver = FrankaDriver(robot)
    options = {"realtime": True} if mode == "realtime" else {}
    with tempfile.TemporaryDirectory() as folder:
        path = f"{folder}/scenario.yaml"
        with open(path, "w") as stream:
            stream.write(dump_scenario(robot))
        with StandIn(path, driver.built.initial_positions, **options) as stand:
            robot.driver.hostname = stand.hostname
            driver.stand_in = stand
            result = driver.run()
    summary = summarize(result, robot)
    cycles = driver.cycle_times[: driver.cycles] * 1e9
    print(f"stand-in ({mode}), {duration:g} s: {summary['verdict']}, "
          f"max h {summary['max_constraint_value']} m, {summary['mode_switches']} switches, "
          f"failure {result.failure}")
    print(f"  {'cycle':15s} {figures(cycles)}   ({cycles.size} cycles)")
    for key in sorted(result.figures):  # the summary's are null for a failed run
        if key.startswith("driver_") or key.startswith("stand_in_"):
            print(f"  {key} = {result.figures[key]}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--duration", type=float, default=30.0)
    parser.add_argument("--stand-in", choices=("lockstep", "realtime"))
    parser.add_argument("--paced", action="store_true", help="a packet every millisecond of wall time")
    parser.add_argument("--fifo", action="store_true",
                        help="the replay at SCHED_FIFO's highest priority, as libfranka's driver thread")
    args = parser.parse_args()
    import pylibfranka

    scenario = load_scenario("fr3-box", overrides=["driver=!FrankaArm {}"], duration=args.duration)
    times, positions, velocities, run = packets(load_scenario("fr3-box", duration=args.duration))
    print(f"fr3-box, {args.duration:g} s in Drake: {times.size} packets; every figure µs, "
          "median / p99 / p99.9 / max")
    with scheduling_kept():
        if args.fifo:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(os.sched_get_priority_max(os.SCHED_FIFO)))
        slow, fast, largest = replay(scenario, times, positions, velocities, pylibfranka.Torques, args.paced)
    print_parts("diagram (ControllerLoop)", DIAGRAM_PARTS, slow)
    print_parts("fast (ControllerCycle)", FAST_PARTS, fast)
    ratio = np.median(slow.sum(axis=1)) / np.median(fast.sum(axis=1))
    print(f"median cycle, diagram / fast: {ratio:.2f}; largest torque difference {largest:.3g} N m")
    f = run.figures
    update = (1e6 * f[f"controller_step_time_{stat}_s"] for stat in ("median", "p99", "max"))
    print("sampled update in the Drake run (safeadmit run's timer): "
          "median {:.1f}, p99 {:.1f}, max {:.1f}".format(*update))
    if args.stand_in:
        drive("fr3-box", args.duration, args.stand_in)


if __name__ == "__main__":
    main()
