"""
The three wings: imports run tools -> nodes -> core, and the core needs no ROS.

The core is tested the way a user without ROS would use it: every core
module is imported in a fresh interpreter, and the core's tests are run
with rclpy and the message packages made unimportable.
"""

import ast
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / 'wrist_singularity'
WINGS = ('core', 'nodes', 'tools')
"""In the order imports may run: a wing imports only from itself and those before it."""

ROS_PACKAGES = ('rclpy', 'rcl_interfaces', 'builtin_interfaces', 'ament_index_python',
                'rpyutils', 'rosidl', 'rmw')
"""Top-level names of ROS Python packages, with every ``*_msgs`` and ``*_srvs``."""

BLOCK_ROS = """
import importlib.abc
import sys

ROS = {ros!r}


class BlockRos(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        top = name.split('.')[0]
        if top.startswith(ROS) or top.endswith(('_msgs', '_srvs')):
            raise ModuleNotFoundError(f'{{name}} is not installed here (blocked by the test)')
        return None


sys.meta_path.insert(0, BlockRos())
""".format(ros=ROS_PACKAGES)


def is_ros(module):
    """
    Say whether a module name belongs to a ROS Python package.

    :param module: dotted module name
    :returns: True for rclpy, message packages and the like
    """
    top = module.split('.')[0]
    return top.startswith(ROS_PACKAGES) or top.endswith(('_msgs', '_srvs'))


def modules_of(wing):
    """
    Return the dotted names of a wing's modules.

    :param wing: ``core``, ``nodes`` or ``tools``
    :returns: sorted list
    """
    return sorted(f'wrist_singularity.{wing}.{path.stem}'
                  for path in (PACKAGE / wing).glob('*.py') if path.stem != '__init__')


def imports_of(path):
    """
    Return every module a file imports, at the top or inside functions.

    :param path: a Python file
    :returns: set of dotted module names
    """
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
            if node.module == 'wrist_singularity' or node.module in (
                    f'wrist_singularity.{wing}' for wing in WINGS):
                found.update(f'{node.module}.{alias.name}' for alias in node.names)
    return found


def wing_of(module):
    """
    Return the wing a package module belongs to, or None.

    :param module: dotted module name
    :returns: ``core``, ``nodes``, ``tools`` or None
    """
    parts = module.split('.')
    if parts[0] != 'wrist_singularity' or len(parts) < 2:
        return None
    return parts[1] if parts[1] in WINGS else None


def test_every_module_sits_in_a_wing():
    loose = [path.name for path in PACKAGE.glob('*.py') if path.name != '__init__.py']
    assert loose == []
    assert all(modules_of(wing) for wing in WINGS)


@pytest.mark.parametrize('wing', WINGS)
def test_imports_never_run_back_up(wing):
    for path in (PACKAGE / wing).glob('*.py'):
        for module in imports_of(path):
            target = wing_of(module)
            if target is not None:
                assert WINGS.index(target) <= WINGS.index(wing), (path.name, module)
            if wing == 'core':
                assert not is_ros(module), (path.name, module)
                assert module.split('.')[0] not in ('matplotlib', 'rosbags'), (path.name, module)


@pytest.mark.parametrize('module', modules_of('core'))
def test_a_core_module_does_not_load_rclpy(module):
    code = ('import importlib, sys\n'
            f'importlib.import_module({module!r})\n'
            "print(sorted(name for name in sys.modules if name.split('.')[0] == 'rclpy'))\n")
    result = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == '[]'


def test_the_core_tests_pass_without_ros():
    # the singular-start matrix (90 s) is collected, so its imports are checked, not run twice
    matrix = 'test/core/test_singular_starts.py::test_it_leaves_the_singular_start'
    code = BLOCK_ROS + (
        'import pytest\n'
        f"sys.exit(pytest.main(['-q', '-p', 'no:cacheprovider', 'test/core', '--deselect', "
        f"'{matrix}']))\n")
    result = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                            text=True, timeout=600)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert ' passed' in result.stdout


def test_the_blocker_does_block():
    code = BLOCK_ROS + 'import rclpy\n'
    result = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode != 0
    assert 'not installed here' in result.stderr


def public_functions(path):
    """
    Return a module's public functions and public methods of public classes.

    :param path: a Python file
    :returns: list of ``(qualified name, ast.FunctionDef)``
    """
    found = []
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.FunctionDef) and not node.name.startswith('_'):
            found.append((node.name, node))
        elif isinstance(node, ast.ClassDef) and not node.name.startswith('_'):
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and (
                        not item.name.startswith('_') or item.name == '__init__'):
                    found.append((f'{node.name}.{item.name}', item))
    return found


@pytest.mark.parametrize('module', modules_of('core'))
def test_the_core_public_api_has_type_hints(module):
    path = PACKAGE / 'core' / f"{module.rsplit('.', 1)[1]}.py"
    missing = []
    for name, function in public_functions(path):
        arguments = function.args.args + function.args.kwonlyargs
        unhinted = [a.arg for a in arguments if a.annotation is None and a.arg not in ('self',)]
        if unhinted or (function.returns is None and function.name != '__init__'):
            missing.append(f'{name}({", ".join(unhinted)})')
    assert missing == []
