"""
The docs say what the code does: parameters, the params file, generated tables, links.

Tables in the docs that a command generates are marked with the file it
wrote (``<!-- table: FILE -->`` before a table, or ``<!-- file: FILE -->``
and ``<!-- file end -->`` around a longer text) and must equal that file;
the parameter tables and the shipped params file are regenerated from the
nodes' declarations and compared.
"""

from pathlib import Path
import re

import pytest
from wrist_singularity.tools import parameter_docs
import yaml

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / 'README.md'
DOCS = sorted((ROOT / 'docs').glob('*.md'))


def test_the_parameter_tables_and_the_params_file_are_the_nodes_declarations():
    # one source: the nodes' Spec tables; the tool writes the tables and the file from them
    for path, text in parameter_docs.generated(ROOT).items():
        assert path.read_text() == text, (f'{path.name} is out of date: run python -m '
                                          'wrist_singularity.tools.parameter_docs')


def test_the_params_file_gives_every_parameter_its_default_and_type():
    config = yaml.safe_load((ROOT / 'config' / 'wrist_singularity.yaml').read_text())
    for name, module in parameter_docs.NODES:
        values = config[f'/**/{name}']['ros__parameters']
        specs = {spec.name: spec for spec in module.PARAMETERS}
        assert set(values) == set(specs)
        for key, value in values.items():
            assert type(value) is type(specs[key].default), key
            assert value == specs[key].default, key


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


@pytest.mark.parametrize('doc', [README] + DOCS, ids=lambda path: path.name)
def test_quoted_files_are_the_files_their_command_wrote(doc):
    for source, quoted in re.findall(r'<!-- file: (\S+) -->\n(.*?)\n<!-- file end -->',
                                     doc.read_text(), re.DOTALL):
        assert quoted.strip() == (ROOT / source).read_text().strip(), f'{doc.name}: {source}'


@pytest.mark.parametrize('doc', [README] + DOCS, ids=lambda path: path.name)
def test_links_and_images_resolve(doc):
    for target in re.findall(r'\]\(([^)#\s]+)(?:#[^)]*)?\)', doc.read_text()):
        if '://' in target:
            continue
        assert (doc.parent / target).exists(), f'{doc.name}: {target}'


def section(text, title):
    """
    Return one section of a doc, from its heading to the next heading of its level or above.

    :param text: the doc
    :param title: the heading's text, without its hashes
    :returns: the section's text
    """
    heading = re.search(rf'^(#+) {re.escape(title)}\n', text, re.MULTILINE)
    assert heading, f'no section {title!r}'
    body = text[heading.end():]
    end = re.search(rf'^#{{1,{len(heading.group(1))}}} ', body, re.MULTILINE)
    return body[:end.start()] if end else body


def test_the_readme_names_every_value_of_the_policy_parameter():
    from wrist_singularity.core.policies import POLICIES
    sentence = re.search(r"The controller's `policy`\s+parameter is one of (.*?)\.",
                         README.read_text(), re.DOTALL).group(1)
    assert set(re.findall(r'`(\w+)`', sentence)) == set(POLICIES)


def test_the_readme_recommends_for_each_arm_what_the_arm_doc_does():
    # the arm doc's table is the recommendation, from the random paths; the README repeats it
    table = re.search(r'\| arm \| policy and setting \|\n\|---\|---\|\n((?:\|.*\n)+)',
                      (ROOT / 'docs' / 'arm.md').read_text()).group(1)
    recommended = section(README.read_text(), 'On a whole arm')
    for row in table.strip().splitlines():
        setting = row.split('|')[2]
        for name in re.findall(r'`([^`]+)`', setting):
            assert f'`{name}`' in recommended, f'the README does not recommend {name}'
        for angle in re.findall(r'\(([\d.]+°)\)', setting):
            assert angle in recommended
