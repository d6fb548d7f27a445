# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
"""The controller node in-process over real DDS: inputs by name, position-only, parameters."""

import numpy as np
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from ftde_control.nodes.controller import ControllerNode
from ftde_msgs_py.conversions import joint_state_msg, labels_of, seconds_to_time
from ftde_msgs_py.qos import COMMAND_QOS, STATE_QOS
from ftde_msgs_py.topics import (
    CONTROLLER_STATE_RESOLVED,
    DIAGNOSTICS,
    EFFORT_COMMANDS,
    JOINT_STATES,
    REFERENCE_RESOLVED,
)


class Probe:
    """A test node that plays a lockstep arm: publish a state, wait for its command."""

    def __init__(self, context, executor, spin_until):
        self.spin_until = spin_until
        import rclpy.node

        self.node = rclpy.node.Node('probe', context=context)
        self.publisher = self.node.create_publisher(JointState, JOINT_STATES, STATE_QOS)
        self.commands = []
        self.node.create_subscription(
            Float64MultiArray,
            EFFORT_COMMANDS,
            lambda msg: self.commands.append(list(msg.data)),
            COMMAND_QOS,
        )
        self.executor = executor
        executor.add_node(self.node)

    def wait_for(self, controller, count=1):
        assert self.spin_until(
            self.executor,
            lambda: (
                self.publisher.get_subscription_count() >= count
                and controller.count_publishers(EFFORT_COMMANDS) >= 1
            ),
            10.0,
        )

    def play(self, states):
        """Publish each JointState and wait for the command it causes."""
        for msg in states:
            expected = len(self.commands) + 1
            self.publisher.publish(msg)
            assert self.spin_until(self.executor, lambda: len(self.commands) >= expected, 5.0), (
                'no command came'
            )
        return self.commands


def _states(
    names=('joint1', 'joint2'), order=(0, 1), velocity=lambda k: [0.0, 0.0], extra=False, count=30
):
    states = []
    for k in range(count):
        q = [0.2 + 0.001 * k, 0.2 - 0.0005 * k]
        dq = velocity(k)
        effort = [0.0, 0.0]
        listed = [names[i] for i in order]
        position = [q[i] for i in order]
        velocities = [dq[i] for i in order]
        if extra:
            listed, position, velocities, effort = (
                listed + ['gripper'],
                position + [7.0],
                velocities + [9.0],
                effort + [0.0],
            )
        stamp = seconds_to_time((k + 1) * 1e-3)  # a zero stamp is refused (unset) on a wall clock
        states.append(joint_state_msg(listed, position, velocities, effort, stamp))
    return states


#: what the tests of the law's behaviour run with: the paper's start (a sine from t = 0, no
#: blend) and limits that the paper's first-sample torques (~3.3 kN m) stay within
PAPER_START = {
    'effort_limits': [5000.0, 5000.0],
    'reference.type': 'sine',
    'start_blend_time': 0.0,
}


def _run(context, spin_until, states, **parameters):
    executor = SingleThreadedExecutor(context=context)
    parameters = {**PAPER_START, **parameters}
    overrides = [Parameter(name, value=value) for name, value in parameters.items()]
    controller = ControllerNode(context=context, parameter_overrides=overrides)
    executor.add_node(controller)
    probe = Probe(context, executor, spin_until)
    probe.wait_for(controller)
    try:
        return np.array(probe.play(states))
    finally:
        executor.remove_node(controller)
        controller.destroy_node()
        probe.node.destroy_node()


def test_answers_a_joint_state_with_a_finite_torque(ros_context, spin_until):
    commands = _run(ros_context, spin_until, _states(count=1))
    assert commands.shape == (1, 2) and np.all(np.isfinite(commands))
    assert np.any(commands != 0.0)


def test_position_only_ignores_garbage_velocities(ros_context, spin_until):
    rng = np.random.default_rng(1)
    honest = _run(ros_context, spin_until, _states(), law='ft_tde_ob')
    garbage = _run(
        ros_context,
        spin_until,
        _states(velocity=lambda k: list(rng.normal(scale=1e3, size=2))),
        law='ft_tde_ob',
    )
    np.testing.assert_array_equal(honest, garbage)
    # ...whereas a state-feedback law does use them
    honest_ft = _run(ros_context, spin_until, _states(), law='ft_tde')
    garbage_ft = _run(
        ros_context, spin_until, _states(velocity=lambda k: [5.0, -5.0]), law='ft_tde'
    )
    assert np.abs(honest_ft - garbage_ft).max() > 1.0


def test_joints_matched_by_name_in_any_order_with_extra_joints(ros_context, spin_until):
    ordered = _run(ros_context, spin_until, _states())
    shuffled = _run(ros_context, spin_until, _states(order=(1, 0), extra=True))
    np.testing.assert_array_equal(ordered, shuffled)


def test_effort_limits_bound_published_torques(ros_context, spin_until):
    commands = _run(ros_context, spin_until, _states(count=5), effort_limits=[50.0, 20.0])
    assert np.all(np.abs(commands) <= [50.0, 20.0]) and np.any(np.abs(commands) == 50.0)


def test_runtime_parameters_are_validated(ros_context):
    controller = ControllerNode(context=ros_context)
    try:
        refused = controller.set_parameters([Parameter('ft.xi', value=1.5)])[0]
        assert not refused.successful and 'xi' in refused.reason
        refused = controller.set_parameters([Parameter('joints', value=['a', 'b'])])[0]
        assert not refused.successful
        accepted = controller.set_parameters([Parameter('ft.l1', value=[10.0, 10.0])])[0]
        assert accepted.successful
        assert controller.get_parameter('ft.xi').value == 0.8  # the refused value did not stick
    finally:
        controller.destroy_node()


def test_follows_a_joint_trajectory_from_the_reference_topic(ros_context, spin_until):
    """reference.type 'topic': a JointTrajectory (joints by name) becomes q_d, q̇_d, q̈_d.

    A new one mid-motion starts from the current reference state; a malformed one is refused.
    """
    import rclpy.node
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    executor = SingleThreadedExecutor(context=ros_context)
    controller = ControllerNode(
        context=ros_context,
        parameter_overrides=[
            Parameter('reference.type', value='topic'),
            Parameter('law', value='tdc'),
            Parameter('feedback_timeout', value=10.0),
            Parameter('effort_limits', value=[5000.0, 5000.0]),
            Parameter('state_decimation', value=1),  # the test reads every state
        ],
    )  # the test pauses between samples
    executor.add_node(controller)
    probe = Probe(ros_context, executor, spin_until)
    states_seen = []
    probe.node.create_subscription(
        Float64MultiArray, CONTROLLER_STATE_RESOLVED, lambda m: states_seen.append(m), 10
    )
    sender = rclpy.node.Node('planner', context=ros_context)
    trajectory_pub = sender.create_publisher(JointTrajectory, REFERENCE_RESOLVED, 10)
    executor.add_node(sender)
    probe.wait_for(controller)
    states = _states(count=60)

    def send(trajectory):
        trajectory_pub.publish(trajectory)
        spin_until(executor, lambda: False, 0.3)

    try:
        probe.play(states[:2])  # before any trajectory: hold
        assert spin_until(executor, lambda: trajectory_pub.get_subscription_count() >= 1, 5.0)
        send(
            JointTrajectory(
                joint_names=['joint2', 'joint1'],
                points=[
                    JointTrajectoryPoint(positions=[-1.0, 1.0], time_from_start=Duration(sec=1))
                ],
            )
        )
        probe.play(states[2:30])
        send(
            JointTrajectory(
                joint_names=['joint1', 'joint2'],
                points=[  # one value for two joints
                    JointTrajectoryPoint(positions=[0.5], time_from_start=Duration(sec=1))
                ],
            )
        )
        probe.play(states[30:31])
        send(
            JointTrajectory(
                joint_names=['joint1', 'joint2'],
                points=[  # no velocities given
                    JointTrajectoryPoint(positions=[0.0, 0.0], time_from_start=Duration(sec=2)),
                    JointTrajectoryPoint(positions=[0.5, 0.5], time_from_start=Duration(sec=3)),
                ],
            )
        )
        probe.play(states[31:60])
        assert spin_until(executor, lambda: len(states_seen) >= 60, 5.0)
    finally:
        for node in (controller, probe.node, sender):
            node.destroy_node()
    rows = [dict(zip(labels_of(m), m.data)) for m in states_seen]
    assert rows[0]['dq_ref:joint1'] == 0.0  # holding
    # 27 ms into a 1 s quintic from (0.2, 0.2) to (1, -1): moving towards the goal, by name
    assert rows[29]['dq_ref:joint1'] > 0.0 > rows[29]['dq_ref:joint2']
    # the malformed trajectory changed nothing: sample 30 continues the first quintic
    assert rows[30]['dq_ref:joint1'] > rows[29]['dq_ref:joint1'] > 0.0
    # the second trajectory starts from the reference's state at sample 30: its velocity and
    # acceleration are kept, so over the next 1 ms q̇_d moves by about q̈_d·1 ms (not to 0)
    for joint in ('joint1', 'joint2'):
        before, after = rows[30][f'dq_ref:{joint}'], rows[31][f'dq_ref:{joint}']
        acceleration = rows[30][f'ddq_ref:{joint}']
        assert abs(after - before) <= 2e-3 * abs(acceleration) + 1e-9 < 0.5 * abs(before), (
            joint,
            before,
            after,
        )


def test_a_trajectory_lacking_joints_is_refused_naming_the_missing_ones(
    ros_context, spin_until, capfd
):
    """The error names the joints the trajectory lacks, not every configured joint.

    Read from the node's console output, which the log call that publishes the line on /rosout
    writes at once. A /rosout listener in this process failed twice beside make
    test-under-load's load: the refusal, logged 0.1 s after the start, had not come 5 s and
    then 15 s later, though the controller's earlier lines had.
    """
    import rclpy.node
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    executor = SingleThreadedExecutor(context=ros_context)
    controller = ControllerNode(
        context=ros_context,
        parameter_overrides=[
            Parameter('reference.type', value='topic'),
            Parameter('joints', value=['shoulder', 'elbow']),
            Parameter('effort_limits', value=[100.0]),
        ],
    )
    executor.add_node(controller)
    sender = rclpy.node.Node('sender', context=ros_context)
    trajectory_pub = sender.create_publisher(JointTrajectory, REFERENCE_RESOLVED, 10)
    executor.add_node(sender)
    console = []

    def refusals():
        console.append(capfd.readouterr().err)
        return [line for line in ''.join(console).splitlines() if 'trajectory refused' in line]

    try:
        assert spin_until(executor, lambda: trajectory_pub.get_subscription_count() >= 1, 5.0)
        trajectory_pub.publish(
            JointTrajectory(
                joint_names=['elbow', 'gripper'],
                points=[
                    JointTrajectoryPoint(positions=[0.1, 0.2], time_from_start=Duration(sec=1))
                ],
            )
        )
        assert spin_until(executor, lambda: refusals(), 15.0), 'no refusal logged'
    finally:
        controller.destroy_node()
        sender.destroy_node()
    (line,) = refusals()
    assert '[ERROR]' in line and '[controller]' in line, line
    assert "lacks joints ['shoulder']" in line, line
    assert "'elbow'" not in line.split('lacks joints')[1].split(';')[0], line


def _diagnostics_after_three_states(ros_context, spin_until, quiet_s, **parameters):
    """Return the first /diagnostics status published ``quiet_s`` after three answered states."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    executor = SingleThreadedExecutor(context=ros_context)
    parameters = {**PAPER_START, **parameters}
    overrides = [Parameter(name, value=value) for name, value in parameters.items()]
    controller = ControllerNode(context=ros_context, parameter_overrides=overrides)
    executor.add_node(controller)
    probe = Probe(ros_context, executor, spin_until)
    reports = []
    probe.node.create_subscription(DiagnosticArray, DIAGNOSTICS, lambda m: reports.append(m), 10)
    probe.wait_for(controller)
    try:
        assert spin_until(executor, lambda: len(reports) >= 1, 3.0)
        assert reports[-1].status[0].level == DiagnosticStatus.WARN  # no joint states yet
        probe.play(_states(count=3))
        spin_until(executor, lambda: False, quiet_s)
        count = len(reports)  # reports from here on were published after the quiet time
        assert spin_until(executor, lambda: len(reports) > count, 3.0)
        return reports[count].status[0]
    finally:
        controller.destroy_node()
        probe.node.destroy_node()


def test_diagnostics_report_tracking_while_feedback_is_fresh(ros_context, spin_until):
    from diagnostic_msgs.msg import DiagnosticStatus

    # the next report comes within 1 s of the last state, well inside feedback_timeout
    status = _diagnostics_after_three_states(ros_context, spin_until, 0.0, feedback_timeout=10.0)
    assert (status.level, status.message) == (DiagnosticStatus.OK, 'tracking')
    assert {kv.key: kv.value for kv in status.values}['commands_sent'] == '3'


def test_diagnostics_report_error_once_feedback_is_stale(ros_context, spin_until):
    from diagnostic_msgs.msg import DiagnosticStatus

    # 0.5 s without joint states is 5 times feedback_timeout: commanding has stopped
    status = _diagnostics_after_three_states(ros_context, spin_until, 0.5, feedback_timeout=0.1)
    assert status.level == DiagnosticStatus.ERROR
    assert status.message.startswith('safe stop: feedback lost: no accepted joint state for')
    assert {kv.key: kv.value for kv in status.values}['commands_sent'] == '3'


def test_a_start_the_arm_applied_nothing_of_gets_a_new_command_writer(
    ros_context, spin_until, capfd
):
    """An arm reporting zero effort under commands: the stop, and a new writer from then on.

    (Over DDS a restarted arm was seen to get nothing from a writer matched with it; a new
    writer delivered. Here the arm's reports alone make the fault; the test checks the remedy:
    the zeros go out on both writers, and the old one goes once the hold is over.)
    """
    executor = SingleThreadedExecutor(context=ros_context)
    parameters = {
        **PAPER_START,
        'use_measured_effort': True,
        'stop_hold_time': 0.2,
        'effort_mismatch_timeout': 0.05,
    }
    overrides = [Parameter(name, value=value) for name, value in parameters.items()]
    controller = ControllerNode(context=ros_context, parameter_overrides=overrides)
    executor.add_node(controller)
    probe = Probe(ros_context, executor, spin_until)
    probe.wait_for(controller)

    def writers():
        infos = probe.node.get_publishers_info_by_topic(EFFORT_COMMANDS)
        return {bytes(info.endpoint_gid) for info in infos}

    try:
        first = writers()
        assert len(first) == 1, first
        states = _states(count=3000)  # zero effort reported throughout
        k, renewed_at, console = 0, None, ''
        while k < len(states) and renewed_at is None:
            probe.publisher.publish(states[k])
            k += 1
            spin_until(executor, lambda: False, 0.002)
            console += capfd.readouterr().err
            if 'new DDS writer' in console:
                renewed_at = len(probe.commands)
        assert renewed_at is not None, f'no renewal after {k} states\n{console}'
        assert any(np.any(c) for c in probe.commands[:renewed_at])  # it had commanded
        assert 'safe stop: the arm does not apply the commands' in console

        def zeros_after_renewal():
            return [
                i for i in range(renewed_at, len(probe.commands)) if not np.any(probe.commands[i])
            ]

        assert spin_until(executor, lambda: zeros_after_renewal(), 5.0), probe.commands[-3:]
        # no state comes, so no resume: after the hold (0.2 s) the old writer goes, and the
        # new one is the topic's only writer
        assert spin_until(executor, lambda: len(writers()) == 1 and writers() != first, 5.0), (
            writers(),
            first,
        )
        assert not any(np.any(c) for c in probe.commands[zeros_after_renewal()[0] :])
        # the new writer delivers: fresh states start the law again, and its torques come
        before = len(probe.commands)
        for msg in states[k : k + 20]:
            probe.publisher.publish(msg)
            spin_until(executor, lambda: False, 0.002)
        assert spin_until(executor, lambda: any(np.any(c) for c in probe.commands[before:]), 5.0), (
            probe.commands[before:]
        )
    finally:
        executor.remove_node(controller)
        controller.destroy_node()
        probe.node.destroy_node()


def test_states_faster_than_the_rate_are_commanded_at_the_rate_the_rest_superseded(
    ros_context, spin_until
):
    """A driver at 8 states a period: about one command a tick.

    The others, never judged, are counted as superseded in /diagnostics (ControllerRuntime.defers).
    """
    from diagnostic_msgs.msg import DiagnosticArray

    executor = SingleThreadedExecutor(context=ros_context)
    parameters = {'effort_limits': [50.0, 50.0], 'reference.type': 'hold', 'rate_hz': 100.0}
    overrides = [Parameter(name, value=value) for name, value in parameters.items()]
    controller = ControllerNode(context=ros_context, parameter_overrides=overrides)
    executor.add_node(controller)
    probe = Probe(ros_context, executor, spin_until)
    reports = []
    probe.node.create_subscription(DiagnosticArray, DIAGNOSTICS, reports.append, 10)
    probe.wait_for(controller)
    try:
        # 800 states stamped 1.25 ms apart (8 a period of the controller's 100 Hz), the last
        # stamped now; each taken by the controller before the next is sent (its reader keeps
        # one), and the ticks come on the wall clock meanwhile
        sent, start = 800, controller.get_clock().now().nanoseconds * 1e-9 - 1.0
        for k in range(sent):
            stamp = seconds_to_time(start + 0.00125 * k)
            probe.publisher.publish(joint_state_msg(['joint1', 'joint2'], [0.2, 0.2], stamp=stamp))
            for _ in range(2):
                executor.spin_once(timeout_sec=0.0)
        count = len(reports)
        assert spin_until(executor, lambda: len(reports) > count, 3.0)
        values = {kv.key: kv.value for kv in reports[-1].status[0].values}
        commands, superseded = int(values['commands_sent']), int(values['samples_superseded'])
        # about one command a tick, not one a state: the others superseded
        assert 1 <= commands <= 0.6 * sent, (commands, sent)
        assert superseded >= 0.2 * sent, (superseded, sent, values)
        assert int(values['samples_accepted']) + superseded <= sent
    finally:
        controller.destroy_node()
        probe.node.destroy_node()


def test_the_tick_timer_sleeps_while_the_arm_paces_the_loop_and_wakes_for_an_early_state(
    ros_context, spin_until
):
    """States a period apart are answered on arrival, with the tick timer cancelled.

    One that comes early waits for a tick: the timer runs again, and its tick commands it.
    """
    executor = SingleThreadedExecutor(context=ros_context)
    parameters = {'effort_limits': [50.0, 50.0], 'reference.type': 'hold', 'rate_hz': 100.0}
    overrides = [Parameter(name, value=value) for name, value in parameters.items()]
    controller = ControllerNode(context=ros_context, parameter_overrides=overrides)
    executor.add_node(controller)
    probe = Probe(ros_context, executor, spin_until)
    probe.wait_for(controller)
    try:
        start = controller.get_clock().now().nanoseconds * 1e-9 - 1.0
        states = [
            joint_state_msg(
                ['joint1', 'joint2'], [0.2, 0.2], stamp=seconds_to_time(start + 0.01 * k)
            )
            for k in range(20)
        ]
        probe.play(states)  # each answered on arrival, 10 ms (a period) apart
        assert controller._tick_timer.is_canceled()
        count = len(probe.commands)
        early = seconds_to_time(start + 0.19 + 0.002)  # 2 ms after the last: not spaced
        probe.publisher.publish(joint_state_msg(['joint1', 'joint2'], [0.2, 0.2], stamp=early))
        assert spin_until(executor, lambda: not controller._tick_timer.is_canceled(), 2.0)
        assert spin_until(executor, lambda: len(probe.commands) > count, 2.0), 'no tick came'
    finally:
        executor.remove_node(controller)
        controller.destroy_node()
        probe.node.destroy_node()


def test_while_commanding_the_watchdog_wakes_at_the_feedback_deadline_and_stops_on_time(
    ros_context, spin_until
):
    """The watchdog checks at the last state's arrival plus feedback_timeout, not every 10 ms.

    Feedback loss is still found then: the stop's zero torque comes at the deadline.
    """
    import time

    from ftde_control.nodes.controller import WATCHDOG_PERIOD

    executor = SingleThreadedExecutor(context=ros_context)
    parameters = {**PAPER_START, 'feedback_timeout': 0.3}
    overrides = [Parameter(name, value=value) for name, value in parameters.items()]
    controller = ControllerNode(context=ros_context, parameter_overrides=overrides)
    executor.add_node(controller)
    probe = Probe(ros_context, executor, spin_until)
    probe.wait_for(controller)
    try:
        probe.play(_states(count=30))
        last = time.monotonic()  # the last state was accepted before this
        assert spin_until(executor, lambda: controller._watchdog_period > 0.1, 1.0)
        count = len(probe.commands)
        assert spin_until(executor, lambda: len(probe.commands) > count, 3.0), 'no stop came'
        elapsed = time.monotonic() - last
        assert probe.commands[count] == [0.0, 0.0]
        assert 0.25 <= elapsed <= 0.3 + 0.25, elapsed  # at the deadline (a loaded machine: +)
        assert controller._watchdog_period == WATCHDOG_PERIOD  # the hold's zeros: short again
    finally:
        executor.remove_node(controller)
        controller.destroy_node()
        probe.node.destroy_node()


def test_a_flooding_arm_is_read_at_the_tick_and_one_no_faster_than_the_rate_by_callback(
    ros_context, spin_until
):
    """States at 25 a period: read at the tick from a polled reader, commanded at the rate.

    When they slow to half the rate, each is taken by a callback and answered on arrival.
    """
    import time

    executor = SingleThreadedExecutor(context=ros_context)
    parameters = {'effort_limits': [50.0, 50.0], 'reference.type': 'hold', 'rate_hz': 100.0}
    overrides = [Parameter(name, value=value) for name, value in parameters.items()]
    controller = ControllerNode(context=ros_context, parameter_overrides=overrides)
    executor.add_node(controller)
    probe = Probe(ros_context, executor, spin_until)
    probe.wait_for(controller)
    t = controller.get_clock().now().nanoseconds * 1e-9 - 5.0

    def taken(stamp: float) -> bool:
        """Whether the callbacks have taken the state stamped ``stamp`` (or none serves)."""
        arrived = controller.runtime.intake.arrival_stamp
        return controller._polled is not None or (arrived is not None and arrived >= stamp)

    def publish_for(seconds, period):
        """Publish states ``period`` s apart for ``seconds``; returns how many.

        Each is taken by the node's callback before the next goes out (its reader keeps one
        state): on a busy machine, this process once published too slowly for its states to
        reach the node as a flood, and DDS dropped those it published faster than it spun.
        """
        nonlocal t
        published = 0
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            t += period
            stamp = seconds_to_time(t)
            probe.publisher.publish(joint_state_msg(['joint1', 'joint2'], [0.2, 0.2], stamp=stamp))
            published += 1
            deadline = time.monotonic() + period
            while True:  # spin for a period of the states (at least once), until it is taken
                executor.spin_once(timeout_sec=0.0)
                now = time.monotonic()
                if now >= deadline and (taken(t - 1e-6) or now >= deadline + 1.0):
                    break
        return published

    try:
        publish_for(1.5, 4e-4)  # 2.5 kHz, the controller at 100 Hz
        assert controller._polled is not None and controller._state_sub is None
        count = len(probe.commands)
        publish_for(1.0, 4e-4)
        commanded = len(probe.commands) - count
        assert 50 <= commanded <= 110, commanded  # about one a tick (100 in 1 s), not 2,500
        publish_for(1.5, 0.02)  # 50 Hz: no faster than the rate
        assert controller._polled is None and controller._state_sub is not None
        count = len(probe.commands)
        published = publish_for(0.5, 0.02)
        spin_until(executor, lambda: len(probe.commands) - count >= published, 1.0)
        assert len(probe.commands) - count >= published - 1, (published, probe.commands[count:])
    finally:
        executor.remove_node(controller)
        controller.destroy_node()
        probe.node.destroy_node()


def test_without_control_msgs_no_action_is_served_and_the_node_says_so_once(
    ros_context, capfd, monkeypatch
):
    """control_msgs is optional: the node runs, ~/follow_joint_trajectory is not served."""
    from ftde_control.nodes import trajectory_action

    monkeypatch.setattr(trajectory_action, 'FollowJointTrajectory', None)
    controller = ControllerNode(
        context=ros_context,
        parameter_overrides=[
            Parameter('reference.type', value='topic'),
            Parameter('effort_limits', value=[300.0, 100.0]),
        ],
    )
    try:
        assert controller._trajectory_action is None
        assert controller.lifecycle_state == 'active'
    finally:
        controller.destroy_node()
    said = [line for line in capfd.readouterr().err.splitlines() if 'control_msgs' in line]
    assert len(said) == 1 and 'is not served' in said[0], said
