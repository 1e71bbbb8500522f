"""
The three wings: imports run tools -> nodes -> core, and the core needs no ROS.

The core is tested the way a user without ROS would use it: every core
module, its subpackages' included, is imported in a fresh interpreter; no
core module or core test imports ROS, even inside a function; and the core's
tests are collected, and a sample of them run, with rclpy and the message
packages made unimportable.
"""

import ast
from pathlib import Path
import re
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


def files_of(wing):
    """
    Return a wing's Python files, its subpackages' (``core/policies``) included.

    :param wing: ``core``, ``nodes`` or ``tools``
    :returns: sorted list of paths
    """
    return sorted((PACKAGE / wing).rglob('*.py'))


def module_of(path):
    """
    Return the dotted name of a package file's module.

    :param path: a file under the package
    :returns: e.g. ``wrist_singularity.core.policies.base``
    """
    parts = path.relative_to(ROOT).with_suffix('').parts
    return '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)


def modules_of(wing):
    """
    Return the dotted names of a wing's modules, its subpackages' included.

    :param wing: ``core``, ``nodes`` or ``tools``
    :returns: sorted list
    """
    return [module_of(path) for path in files_of(wing) if path.stem != '__init__']


def imports_in(tree):
    """
    Return every module a syntax tree imports, at its top or inside its functions.

    :param tree: an ``ast`` node: a module, a function, one statement
    :returns: set of dotted module names
    """
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            found.add(node.module)
            if node.module == 'wrist_singularity' or node.module in (
                    f'wrist_singularity.{wing}' for wing in WINGS):
                found.update(f'{node.module}.{alias.name}' for alias in node.names)
    return found


def imports_of(path):
    """
    Return every module a file imports, at the top or inside functions.

    :param path: a Python file
    :returns: set of dotted module names
    """
    return imports_in(ast.parse(path.read_text()))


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
    # the policies' subpackage is checked with the rest (before, only the wings' top level)
    assert 'wrist_singularity.core.policies.tolerance' in modules_of('core')


@pytest.mark.parametrize('wing', WINGS)
def test_imports_never_run_back_up(wing):
    for path in files_of(wing):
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


CORE_TESTS = ROOT / 'test' / 'core'
SAMPLE = ('test_kinematics.py', 'test_policies.py', 'test_free_axes.py')
"""Core test modules run again with ROS blocked: the wrist's kinematics, the policies, an arm."""


def ros_reached(path, seen=None):
    """
    Return a ROS module a file imports, itself or through the package's modules, or None.

    :param path: a Python file
    :param seen: package modules already followed
    :returns: ``(chain of modules, ROS module)``, or None
    """
    seen = set() if seen is None else seen
    for module in sorted(imports_of(path)):
        if is_ros(module):
            return [], module
        target = ROOT.joinpath(*module.split('.'))
        if wing_of(module) is None or module in seen:
            continue
        seen.add(module)
        for candidate in (target.with_suffix('.py'), target / '__init__.py'):
            if candidate.is_file():
                found = ros_reached(candidate, seen)
                if found is not None:
                    return [module, *found[0]], found[1]
    return None


def ros_fixtures(path):
    """
    Return the names of a conftest's functions that import ROS, or take such a fixture.

    :param path: a conftest file
    :returns: set of names
    """
    functions = [node for node in ast.parse(path.read_text()).body
                 if isinstance(node, ast.FunctionDef)]
    found = set()
    for function in functions:  # in file order: a fixture comes after those it takes
        arguments = {argument.arg for argument in function.args.args}
        if arguments & found or any(is_ros(module) or wing_of(module) not in (None, 'core')
                                    for module in imports_in(function)):
            found.add(function.name)
    return found


def test_the_core_tests_reach_no_ros_even_through_a_tool():
    for path in [*sorted(CORE_TESTS.glob('*.py')), ROOT / 'test' / 'arm_cases.py']:
        assert ros_reached(path) is None, path.name
    # the shared conftest imports rclpy inside its ROS fixtures only, which no core test takes
    shared = ROOT / 'test' / 'conftest.py'
    top_level = [node for node in ast.parse(shared.read_text()).body
                 if isinstance(node, (ast.Import, ast.ImportFrom))]
    assert not any(is_ros(module) for node in top_level for module in imports_in(node))
    fixtures = ros_fixtures(shared)
    assert {'context', 'loop', 'each_loop'} <= fixtures
    for path in sorted(CORE_TESTS.glob('*.py')):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef):
                taken = {argument.arg for argument in node.args.args} & fixtures
                assert not taken, (path.name, node.name, taken)
    # the check sees through the package: a tool that runs the nodes reaches rclpy
    assert ros_reached(PACKAGE / 'tools' / 'in_process.py')[1].startswith('rclpy')


def blocked_pytest(*arguments):
    """
    Run pytest in a fresh interpreter with every ROS package made unimportable.

    :param arguments: pytest's arguments
    :returns: the finished ``subprocess.CompletedProcess``
    """
    code = BLOCK_ROS + (
        'import pytest\n'
        f"sys.exit(pytest.main(['-q', '-p', 'no:cacheprovider', *{list(arguments)!r}]))\n")
    return subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                          text=True, timeout=600)


def test_the_core_tests_are_collected_and_a_sample_passes_without_ros():
    # every core test module and fixture imports without ROS; running all of them again
    # (50 s) would add nothing the import checks above and this sample do not
    collected = blocked_pytest('--collect-only', str(CORE_TESTS))
    assert collected.returncode == 0, collected.stdout[-3000:] + collected.stderr[-3000:]
    count = int(re.search(r'(\d+) tests collected', collected.stdout).group(1))
    assert count > 1000
    sample = blocked_pytest(*(str(CORE_TESTS / name) for name in SAMPLE))
    assert sample.returncode == 0, sample.stdout[-3000:] + sample.stderr[-3000:]
    assert re.search(r'\d+ passed', sample.stdout)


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
    path = ROOT.joinpath(*module.split('.')).with_suffix('.py')
    missing = []
    for name, function in public_functions(path):
        arguments = function.args.args + function.args.kwonlyargs
        unhinted = [a.arg for a in arguments if a.annotation is None and a.arg not in ('self',)]
        if unhinted or (function.returns is None and function.name != '__init__'):
            missing.append(f'{name}({", ".join(unhinted)})')
    assert missing == []
