"""
Stopping a node process the way Ctrl-C in a terminal would.

``ros2 run`` does not forward SIGINT to its child, so processes started by
this package's tools and tests get a session (process group) of their own
and the signal goes to the whole group.
"""

import os
import signal
import subprocess


def stop_process_group(process, sig=signal.SIGINT, timeout=10.0):
    """
    Signal a process's group, wait for it, and SIGKILL it after ``timeout``.

    :param process: a ``subprocess.Popen`` started with ``start_new_session=True``
    :param sig: the signal to send first
    :param timeout: seconds to wait before SIGKILL
    :returns: ``(exit status, stderr text or None)``
    """
    if process.poll() is None:
        os.killpg(process.pid, sig)
    try:
        _, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        _, stderr = process.communicate()
    return process.returncode, stderr
