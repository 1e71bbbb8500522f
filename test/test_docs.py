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
