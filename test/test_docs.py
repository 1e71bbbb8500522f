"""
The docs say what the code does: parameters, the params file, tables, links, the licence.

Tables in the docs that a command generates are marked with the file it
wrote (``<!-- table: FILE -->``) and must equal that file; the parameter
tables and the shipped params file must list exactly the declared
parameters with their defaults.
"""

import math
from pathlib import Path
import re
import xml.etree.ElementTree as ElementTree

import pytest
from wrist_singularity.core.policies import POLICIES
from wrist_singularity.nodes import (command_node, controller_node, markers_node, plant_node,
                                     tip_pose_node)
import yaml

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / 'README.md'
DOCS = sorted((ROOT / 'docs').glob('*.md'))
INTERFACES = (ROOT / 'docs' / 'interfaces.md').read_text()
NODES = {'command': command_node, 'controller': controller_node, 'plant': plant_node,
         'tip_pose': tip_pose_node, 'markers': markers_node}


def parameter_rows(node_name):
    """
    Return the names in a node's parameter table in docs/interfaces.md.

    :param node_name: a key of ``NODES``
    :returns: dict of name to the table row
    """
    section = INTERFACES.split(f'\n{node_name}:\n', 1)[1]
    rows = {}
    for line in section.splitlines()[1:]:
        if line and not line.startswith('|'):
            break
        match = re.match(r'\| `(\w+)` \|', line)
        if match:
            rows[match.group(1)] = line
    return rows


@pytest.mark.parametrize('node_name', NODES)
def test_the_parameter_tables_list_exactly_the_declared_parameters(node_name):
    specs = NODES[node_name].PARAMETERS
    rows = parameter_rows(node_name)
    assert set(rows) == {spec.name for spec in specs}
    for spec in specs:
        if isinstance(spec.default, float):
            row = rows[spec.name]
            assert (f'{spec.default:.4f}'.rstrip('0').rstrip('.') in row
                    or f'{spec.default:.1f}' in row), spec.name


def test_the_docs_state_the_paper_theta_default():
    spec = next(s for s in controller_node.PARAMETERS if s.name == 'redundancy_rate')
    assert spec.default == pytest.approx(math.pi / 8)
    assert '0.3927 (π/8' in INTERFACES


@pytest.mark.parametrize('node_name', NODES)
def test_the_params_file_lists_every_parameter_at_its_default(node_name):
    config = yaml.safe_load((ROOT / 'config' / 'wrist_singularity.yaml').read_text())
    # wildcard keys, so the file applies under any namespace and remapped node name
    values = config[f'/**/{node_name}']['ros__parameters']
    specs = {spec.name: spec for spec in NODES[node_name].PARAMETERS}
    assert set(values) == set(specs)
    for name, value in values.items():
        default = specs[name].default
        assert type(value) is type(default), name
        if isinstance(default, float):
            assert value == pytest.approx(default, rel=1e-15), name
        else:
            assert value == default, name


def marked_tables(text):
    """
    Return each generated table in a doc with the file it came from.

    :param text: the doc
    :returns: list of ``(file, table text)``
    """
    found = []
    for match in re.finditer(r'<!-- table: (\S+) -->\n((?:\|.*\n?)+)', text):
        found.append((match.group(1), match.group(2).strip()))
    return found


@pytest.mark.parametrize('doc', [README] + DOCS, ids=lambda path: path.name)
def test_generated_tables_are_the_files_their_command_wrote(doc):
    for source, table in marked_tables(doc.read_text()):
        assert table == (ROOT / source).read_text().strip(), f'{doc.name}: {source}'


def test_the_main_table_is_in_the_readme_and_the_paper_page():
    assert marked_tables(README.read_text())
    assert len(marked_tables((ROOT / 'docs' / 'paper.md').read_text())) == 5


def test_the_performance_page_holds_the_latest_benchmark():
    text = (ROOT / 'docs' / 'performance.md').read_text()
    begin, end = '<!-- benchmark: begin -->\n', '\n<!-- benchmark: end -->'
    embedded = text.split(begin, 1)[1].split(end)[0]
    assert embedded.strip() == (ROOT / 'docs' / 'results' / 'benchmark.md').read_text().strip()
    assert 'None Hz' not in embedded


def test_the_reliability_page_quotes_the_refusals_in_full():
    text = (ROOT / 'docs' / 'reliability.md').read_text()
    for marker in ('<!-- reliability table: begin -->', '<!-- reliability table: end -->'):
        assert marker in text
    refusals = re.findall(r'policy must be one of: ([a-z, ]+), got', text)
    assert refusals
    assert all(refusal.split(', ') == list(POLICIES) for refusal in refusals)


@pytest.mark.parametrize('doc', [README] + DOCS, ids=lambda path: path.name)
def test_links_and_images_resolve(doc):
    for target in re.findall(r'\]\(([^)#\s]+)(?:#[^)]*)?\)', doc.read_text()):
        if '://' in target:
            continue
        assert (doc.parent / target).exists(), f'{doc.name}: {target}'


@pytest.mark.parametrize('doc', [README] + DOCS, ids=lambda path: path.name)
def test_no_doc_speaks_of_issues_or_files_readers_do_not_have(doc):
    text = doc.read_text()
    for phrase in ('issue', 'NOTES.md', 'None Hz', 'cannot rise', 'next issue'):
        assert phrase not in text, f'{doc.name}: {phrase}'


def test_the_readme_is_short_and_has_its_two_commands():
    text = README.read_text()
    assert len(text.splitlines()) <= 200
    assert 'bash .ci/setup && .venv/bin/python -m wrist_singularity.tools.compare' in text
    assert 'bash .ci/setup && .venv/bin/python -m pytest -q test' in text
    assert text.count('![') == 1


def test_the_licence_file_is_the_one_package_xml_names():
    package = ElementTree.parse(ROOT / 'package.xml').getroot()
    assert package.findtext('license') == 'Apache-2.0'
    licence = (ROOT / 'LICENSE').read_text()
    assert 'Apache License' in licence and 'Version 2.0, January 2004' in licence
    description = ' '.join(package.findtext('description').split())
    assert all(name in description for name in ('time scaling', 'gradient', 'damped'))
