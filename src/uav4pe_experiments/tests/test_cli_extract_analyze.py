"""The command line: extract --legacy with row matching, analyze and compare, and one-line errors for bad input."""
import shutil
import subprocess
import sys

import pytest

from uav4pe_experiments import cli, extract

LOG_A = 'received: Hover in place\nTake-off complete!\nreceived: Explore\nExplored: 50.0 %\n'
LOG_B = 'received: Explore\nExplored: 100.0 %\nExploration Completed.\nreceived: Land\n'


def _legacy_tree(root):
    folder = root / 'logs' / 'data' / 'simulation' / 'conf1' / 'Exp-22-09-01T10-00-00' / 'map-16A'
    folder.mkdir(parents=True)
    (folder / 'map-16A_logRun_N0_.txt').write_text(LOG_A)
    (folder / 'map-16A_logRun_N1_.txt').write_text(LOG_B)
    return root / 'logs'


def _stored_csv(folder, second_row_area):
    rows = [['simulation', 'conf1', 'Exp-22-09-01T10-00-00', 'map-16A', '0', '0', '50.0', '1', '2',
             '[0, 1, 1, 0, 0]', '[1, 2]'],
            ['simulation', 'conf1', 'Exp-22-09-01T10-00-00', 'map-16A', '1', '0', second_row_area, '0', '1',
             '[0, 0, 1, 0, 0]', '[2]']]
    path = folder / 'simulation_planetExpGlobalResults-22-11-06T22-55-00.csv'
    path.write_text('\t'.join(extract.CSV_COLUMNS) + '\n' + ''.join('\t'.join(r) + '\n' for r in rows))
    return path


def test_extract_legacy_writes_csv_and_counts_matching_rows(tmp_path, capsys):
    tree = _legacy_tree(tmp_path)
    stored = tmp_path / 'stored'
    stored.mkdir()
    _stored_csv(stored, '99.0')
    out = tmp_path / 'out'
    assert cli.main(['extract', '--legacy', str(tree), '--out', str(out), '--compare-with', str(stored),
                     '--quiet']) == 0
    printed = capsys.readouterr().out
    assert '1 of 2 stored rows of simulation_planetExpGlobalResults-22-11-06T22-55-00.csv match exactly' in printed
    assert '1 differ' in printed
    written = list(out.glob('simulation_planetExpGlobalResults-*.csv'))
    assert len(written) == 1
    assert extract.read_csv_rows(written[0])[1][6] == '100.0'


def test_analyze_and_compare_from_the_command_line(tmp_path, capsys):
    tree = _legacy_tree(tmp_path)
    stored = tmp_path / 'stored'
    stored.mkdir()
    csv_path = _stored_csv(stored, '100.0')
    out = tmp_path / 'analysis'
    assert cli.main(['analyze', str(csv_path), '--out', str(out)]) == 0
    assert '2 rows, 2 analysed, 1 successful' in capsys.readouterr().out
    assert (out / 'report.md').is_file() and len(list(out.glob('*.png'))) == 7
    comparison = tmp_path / 'comparison'
    assert cli.main(['compare', str(csv_path), '--baseline', str(csv_path), '--out', str(comparison)]) == 0
    text = (comparison / 'comparison.md').read_text()
    # rows of a CSV without run lengths (and of no 2022 folder) are never compared, and the report says so
    assert 'baseline: 2 of 2 runs have no recorded run length and are left out of every comparison.' in text
    assert '0 tests;' in text
    del tree


@pytest.mark.parametrize('argv, message', [
    (['extract', '--legacy', 'NOWHERE.tar.gz'], 'NOWHERE.tar.gz: no such file or folder'),
    (['extract', 'NOWHERE'], 'NOWHERE: not a folder'),
    (['analyze', 'NOWHERE.csv'], 'NOWHERE.csv: no such file'),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, message):
    assert cli.main(argv) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0] and err[0].startswith('uav4pe-experiments ')


def test_an_empty_folder_is_not_a_data_folder(tmp_path, capsys):
    assert cli.main(['extract', str(tmp_path)]) == cli.EXIT_BAD_INPUT
    assert 'not a campaign data folder' in capsys.readouterr().err


@pytest.mark.parametrize('entry', ['module', 'command'])
def test_entry_points_run(entry):
    command_path = shutil.which('uav4pe-experiments')      # devel/bin or <prefix>/bin, put on PATH by setup.bash
    assert entry == 'module' or command_path, 'uav4pe-experiments is not on PATH (source the workspace setup)'
    command = [sys.executable, '-m', 'uav4pe_experiments.cli'] if entry == 'module' else [command_path]
    done = subprocess.run(command + ['--help'], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    for command in ('run', 'extract', 'analyze', 'compare', 'search'):
        assert command in done.stdout


def test_a_damaged_result_file_is_named(tmp_path, capsys):
    folder = tmp_path / 'data' / 'simulation' / 'conf1' / 'Exp-23-01-01T00-00-00' / 'map-16A'
    folder.mkdir(parents=True)
    (folder / 'map-16A_logRun_N0_result.json').write_text('{\n  "csv_row": [1, 2\n')
    assert cli.main(['extract', str(tmp_path / 'data'), '--out', str(tmp_path / 'r.csv')]) == cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert 'map-16A_logRun_N0_result.json:3: invalid JSON' in err
    (folder / 'map-16A_logRun_N0_result.json').write_text('{"mission": {}}')
    assert cli.main(['extract', str(tmp_path / 'data'), '--out', str(tmp_path / 'r.csv')]) == cli.EXIT_BAD_INPUT
    assert "result file lacks csv_row key 'csv_row'" in capsys.readouterr().err
    assert not (tmp_path / 'r.csv').exists()
