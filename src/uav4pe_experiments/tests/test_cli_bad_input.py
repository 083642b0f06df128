"""Every command-line entry point answers bad input with one line naming the file (or option) and the problem, a
non-zero exit, no traceback, and nothing written: outputs that are files, read-only or under /proc; damaged
manifests, result files and study databases; out-of-range numbers; a header-only CSV."""
import json
import os
import sqlite3
import subprocess
import sys

import pytest

from uav4pe_experiments import extract

CLI = [sys.executable, '-m', 'uav4pe_experiments.cli']
SIM = [sys.executable, '-m', 'uav4pe_experiments.sim_cli']
SMALL_RUN = ['--conf', 'conf0', '--maps', 'map-16A', '--runs', '1', '--max-run-time', '20', '--quiet',
             '--workers', '1']


def unwritable(tmp_path):
    """A folder this process cannot create files in: read-only by its mode, or (root ignores modes) /sys."""
    if os.geteuid() == 0:
        return '/sys/uav4pe-test-output'
    folder = tmp_path / 'read-only'
    folder.mkdir()
    folder.chmod(0o555)
    return str(folder / 'out')


def snapshot(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob('*'))


def run_bad(cmd, cwd, *expected):
    """Run a command that must refuse its input; return its one error line."""
    before = snapshot(cwd)
    result = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=120)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, (result.returncode, result.stderr)
    assert 'Traceback' not in result.stderr and len(lines) == 1, result.stderr
    for text in expected:
        assert text in lines[0], lines[0]
    assert snapshot(cwd) == before, 'something was written'
    return lines[0]


@pytest.fixture
def work(tmp_path):
    folder = tmp_path / 'work'
    folder.mkdir()
    (folder / 'afile').write_text('x\n')
    return folder


def _results_csv(folder):
    path = folder / 'results.csv'
    row = ['simulation', 'conf1', 'Exp-22-09-01T10-00-00', 'map-16A', '0', '1', '100.0', '1', '2',
           '[0, 1, 1, 0, 0]', '[1, 2]']
    path.write_text('\t'.join(extract.CSV_COLUMNS) + '\n' + '\t'.join(row) + '\n')
    return path


def _data_folder(folder, csv_row=None, text=None):
    run = folder / 'data' / 'simulation' / 'conf0' / 'Exp-26-01-01T00-00-00' / 'map-16A'
    run.mkdir(parents=True)
    path = run / ('map-16A_logRun_N0' + extract.RESULT_SUFFIX)
    if text is not None:
        path.write_bytes(text)
    else:
        path.write_text(json.dumps({'csv_row': csv_row}))
    return folder / 'data'


GOOD_ROW = {'type': 'simulation', 'conf': 'conf0', 'expFolder': 'Exp-26-01-01T00-00-00', 'map': 'map-16A',
            'expNumber': 0, 'targetFound': 1, 'exploredArea': 100.0, 'takeoffsCount': 1, 'actionsTotal': 2,
            'actionsCount': [0, 1, 1, 0, 0], 'actionSequence': [1, 2]}


@pytest.mark.parametrize('where', ['file', 'read-only', 'proc'])
def test_outputs_that_cannot_be_written(work, tmp_path, where):
    out = {'file': 'afile', 'read-only': unwritable(tmp_path), 'proc': '/proc/uav4pe-test-output'}[where]
    csv_path = _results_csv(tmp_path)
    data = _data_folder(tmp_path, GOOD_ROW)
    below = out + '/x'  # a file under the output (for commands whose --out is a file)
    run_bad(CLI + ['run', '--out', out] + SMALL_RUN, work, '--out %s' % out)
    run_bad(CLI + ['extract', str(data), '--out', below], work, '--out %s' % below)
    run_bad(CLI + ['analyze', str(csv_path), '--out', out], work, '--out %s' % out)
    run_bad(CLI + ['compare', str(csv_path), '--baseline', str(csv_path), '--out', out], work, '--out %s' % out)
    run_bad(CLI + ['search', '--study-db', below + '.db', '--trials', '1', '--runs', '1', '--maps', 'map-16A',
                   '--quiet'], work, '--study-db %s.db' % below)
    run_bad(CLI + ['search', '--study-db', 'study.db', '--out', below + '.yaml', '--trials', '1', '--quiet'], work,
            '--out %s.yaml' % below)
    run_bad(SIM + ['--out', out, '--conf', 'conf0', '--max-run-time', '20'], work, '--out %s' % out)
    run_bad(CLI + ['report', str(csv_path), '--out', out], work, '--out %s' % out)
    run_bad(CLI + ['replay', '--out', out], work, '--out %s' % out)
    run_bad(CLI + ['notebook', str(csv_path), '--out', below + '.ipynb'], work, '--out %s.ipynb' % below)
    run_bad([sys.executable, '-m', 'uav4pe_hardware.preflight', '--no-mocap', '--fcu-url',
             'udpin://127.0.0.1:9', '--out', below + '.json'], work, '--out %s.json' % below)


@pytest.mark.parametrize('content, message', [
    (b'\x00\x01\xff\xfe\x80', 'not a campaign manifest (not UTF-8 text)'),
    (b'{"format": "uav4pe-experiments/campaign/1", "created": "26-01-01", "mo', 'is not valid JSON'),
    (json.dumps({'format': 'uav4pe-experiments/campaign/1', 'created': 'x', 'mode': 'sim',
                 'experiment_type': 'simulation', 'base_seed': 0, 'runs': 'many', 'maps': ['map-16A'],
                 'confs': []}).encode(), "key 'runs': expected an integer >= 1"),
    (json.dumps({'format': 'uav4pe-experiments/campaign/1', 'created': 'x', 'mode': 'sim',
                 'experiment_type': 'simulation', 'base_seed': 0, 'runs': 1, 'maps': ['map-16A'],
                 'confs': [{'name': 'c', 'source': 's', 'copy': '../../c.yaml', 'exp_dir': 'e',
                            'max_run_time_s': 10}]}).encode(), 'paths inside the campaign folder'),
])
def test_damaged_manifests_given_to_resume(work, content, message):
    (work / 'campaign-26-01-01T00-00-00.json').write_bytes(content)
    run_bad(CLI + ['run', '--resume', 'campaign-26-01-01T00-00-00.json', '--quiet'], work,
            'campaign-26-01-01T00-00-00.json', message)


@pytest.mark.parametrize('row, text, message', [
    (None, b'\xff\xfe garbage', 'not a result file (not UTF-8 text)'),
    (None, b'garbage{', 'invalid JSON'),
    (None, b'[1, 2, 3]', 'lacks csv_row'),
    (dict(GOOD_ROW, exploredArea='lots'), None, "key 'exploredArea': expected a percentage"),
    (dict(GOOD_ROW, actionSequence=[1, 7]), None, "key 'actionSequence'"),
    (dict(GOOD_ROW, conf='a\tb'), None, "key 'conf'"),
])
def test_garbage_result_files_given_to_extract(work, row, text, message):
    data = _data_folder(work, row, text)
    run_bad(CLI + ['extract', str(data), '--out', 'results.csv'], work, '_result.json', message)


def test_garbage_study_databases(work):
    (work / 'garbage.db').write_bytes(b'this is not a database at all' * 10)
    run_bad(CLI + ['search', '--study-db', 'garbage.db', '--trials', '1', '--quiet'], work, 'garbage.db',
            'not an SQLite database')
    other = sqlite3.connect(str(work / 'other.db'))  # a real SQLite database, but not an Optuna study
    other.execute('CREATE TABLE studies (x TEXT)')
    other.commit()
    other.close()
    run_bad(CLI + ['search', '--study-db', 'other.db', '--trials', '1', '--runs', '1', '--maps', 'map-16A',
                   '--max-run-time', '20', '--quiet', '--workers', '1'], work, 'other.db',
            'cannot open it as an Optuna study')


@pytest.mark.parametrize('argv, message', [
    (['run', '--seed', '-5'], 'argument --seed: must be >= 0, got -5'),
    (['run', '--max-run-time', 'inf'], 'argument --max-run-time: must be a positive number of seconds, got inf'),
    (['run', '--max-run-time', 'nan'], 'argument --max-run-time'),
    (['run', '--max-run-time', '-3'], 'argument --max-run-time'),
    (['run', '--runs', '0'], 'argument --runs: must be >= 1'),
    (['run', '--workers', '0'], 'argument --workers: must be >= 1'),
    (['search', '--max-run-time', '-3'], 'argument --max-run-time'),
    (['search', '--seed', '-5'], 'argument --seed'),
    (['search', '--trials', '0'], 'argument --trials'),
])
def test_numbers_out_of_range_are_refused_before_anything_is_made(work, argv, message):
    full = CLI + argv + (['--conf', 'conf0', '--quiet'] if argv[0] == 'run' else ['--quiet'])
    run_bad(full, work, message)


def test_analyze_on_a_header_only_csv(work):
    (work / 'header.csv').write_text('\t'.join(extract.CSV_COLUMNS) + '\n')
    run_bad(CLI + ['analyze', 'header.csv', '--out', 'report'], work, 'header.csv:2: no result rows')
    run_bad(CLI + ['compare', 'header.csv', '--baseline', 'header.csv', '--out', 'report'], work, 'header.csv')
