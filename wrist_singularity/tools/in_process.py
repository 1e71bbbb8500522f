"""
The three nodes and a recorder in one process and one executor.

Used by the tests and the comparison run.  It drives the nodes only through
their ROS interfaces: the ``policy`` parameter through the controller's
parameter services, ``~/reset`` and ``~/start`` through their services, so
what it shows is what ``ros2 param set`` and ``ros2 service call`` do.
Times are wall-clock seconds for the timeouts.
"""

import time

from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from std_srvs.srv import Trigger

from wrist_singularity.nodes.command_node import CommandNode
from wrist_singularity.nodes.controller_node import ControllerNode
from wrist_singularity.nodes.executors import make_executor, spin_until
from wrist_singularity.nodes.plant_node import PlantNode
from wrist_singularity.tools.recorder import RecorderNode


class LoopError(RuntimeError):
    """A step of the in-process loop did not complete; the text says which."""


class InProcessLoop:
    """
    Plant, controller, command and recorder nodes spun by one executor.

    :param context: an initialised ``rclpy.context.Context``
    :param overrides: node name (``plant``, ``controller``, ``command``) to
        a list of ``rclpy.parameter.Parameter``
    :param autostart: whether the command node starts the path by itself
    :param simulated_time: the plant owns the time and steps in lock with the
        controller; the other nodes follow ``/clock``
    :param executor: ``'single'`` (SingleThreadedExecutor) or ``'events'``
        (rclpy's experimental EventsExecutor, driven by ``spin_once`` only,
        since its ``spin()`` processes nothing in these wheels)
    :param record: add the recorder node
    """

    def __init__(self, context, overrides=None, autostart=True, simulated_time=False,
                 executor='single', record=True):
        overrides = dict(overrides or {})
        sim = [Parameter('use_sim_time', value=True)] if simulated_time else []
        self.simulated_time = simulated_time
        self.executor = make_executor(executor, context)
        self.controller = ControllerNode(
            context=context, parameter_overrides=sim + list(overrides.get('controller', [])))
        self.command = CommandNode(context=context, parameter_overrides=[
            *sim, Parameter('autostart', value=autostart), *overrides.get('command', [])])
        self.recorder = RecorderNode(context=context, parameter_overrides=sim) if record else None
        # the plant comes last: its first state, published as it starts, then reaches every
        # node (in one process the middleware matches local endpoints as they are made), and
        # a run records the same states whatever discovery's timing
        self.plant = PlantNode(context=context, parameter_overrides=[
            Parameter('simulated_time', value=simulated_time), *overrides.get('plant', [])])
        self.client = Node('loop_client', context=context, parameter_overrides=sim)
        self.nodes = [node for node in (self.plant, self.controller, self.command,
                                        self.recorder, self.client) if node is not None]
        for node in self.nodes:
            self.executor.add_node(node)
        self._parameter_client = AsyncParameterClient(self.client, 'controller')
        self._reset = self.client.create_client(Trigger, 'plant/reset')
        self._start = self.client.create_client(Trigger, 'command/start')

    def spin_until(self, condition, timeout):
        """
        Spin until ``condition()`` holds or ``timeout`` wall seconds pass.

        :param condition: callable returning a bool
        :param timeout: seconds
        :returns: the last value of ``condition()``
        """
        return spin_until(self.executor, condition, timeout)

    def _wait(self, future, what, timeout=5.0):
        if not self.spin_until(future.done, timeout):
            raise LoopError(f'{what} did not answer within {timeout} s')
        return future.result()

    def set_controller_parameters(self, **values):
        """
        Set controller parameters through its parameter service.

        :param values: parameter name to value
        :returns: list of ``SetParametersResult``, one per parameter
        """
        if not self._parameter_client.wait_for_services(timeout_sec=5.0):
            raise LoopError('the controller parameter services are not up')
        parameters = [Parameter(name, value=value) for name, value in values.items()]
        return self._wait(self._parameter_client.set_parameters(parameters),
                          'set_parameters').results

    def call(self, client, what):
        """
        Call a Trigger service and return its response.

        :param client: a Trigger client
        :param what: the service, for error messages
        :returns: the ``Trigger.Response``
        """
        if not client.wait_for_service(timeout_sec=5.0):
            raise LoopError(f'service {what} is not up')
        return self._wait(client.call_async(Trigger.Request()), what)

    def reset_plant(self):
        """
        Put the wrist back at its initial joints (``plant/reset``).

        :returns: the Trigger response
        """
        return self.call(self._reset, 'plant/reset')

    def start_path(self):
        """
        Run the path again from where the tip is (``command/start``).

        :returns: the Trigger response
        """
        return self.call(self._start, 'command/start')

    def run_path(self, timeout=30.0):
        """
        Spin until the command node has finished the path, then a little more.

        :param timeout: wall seconds
        :returns: True if the path was completed
        """
        started = self.spin_until(lambda: self.command.running, 5.0)
        done = started and self.spin_until(lambda: not self.command.running, timeout)
        end = time.monotonic() + 0.2
        self.spin_until(lambda: time.monotonic() > end, 1.0)
        return bool(done)

    def close(self):
        """Shut down the executor and destroy the nodes."""
        self.executor.shutdown()
        for node in self.nodes:
            node.destroy_node()
