"""compare on an arm: the refusals and the files it writes."""

import csv

from wrist_singularity.tools.compare import main


def test_a_urdf_that_does_not_parse_is_refused_with_exit_2(tmp_path, capsys):
    bad = tmp_path / 'bad.urdf'
    bad.write_text('<robot><link')
    assert main(['--urdf', str(bad), '--output', str(tmp_path / 'out')]) == 2
    assert 'the robot is refused: the robot description is not XML' in capsys.readouterr().err


def test_a_missing_tip_link_is_refused_with_the_links_it_has(tmp_path, capsys):
    assert main(['--robot', 'kr6', '--tip-link', 'flange', '--output', str(tmp_path)]) == 2
    assert "tip link 'flange' is not in the robot description" in capsys.readouterr().err


def test_compare_writes_the_arm_table_for_a_shipped_robot(tmp_path):
    assert main(['--robot', 'ur5e', '--policies', 'scaled', '--no-servo',
                 '--output', str(tmp_path)]) == 0
    with open(tmp_path / 'arm_comparison.csv') as stream:
        rows = list(csv.DictReader(line for line in stream if not line.startswith('#')))
    cases = {row['case']: row for row in rows}
    assert set(cases) == {'line exact', 'line near', 'rotation exact', 'rotation near',
                          'start lost', 'start feasible', 'elbow reach', 'elbow retract'}
    near = cases['line near']
    assert near['outcome'] == 'arrived'
    # the time lost is what the rate limits force on the near miss, within 10 % and a period
    assert float(near['time_lost']) <= 1.1 * float(near['least_lost']) + 0.005
    assert float(near['position_error']) < 1.0
    assert float(near['peak_rate']) <= 1.0 + 1e-9
    assert (tmp_path / 'arm_comparison.md').read_text().startswith('| case | policy |')
    assert (tmp_path / 'arm_comparison.png').stat().st_size > 10_000
