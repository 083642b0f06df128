"""The legacy log importer: the original's line rules, run numbering, bad input and the 2022 reproduction."""
import os
import tarfile
import textwrap

import pytest

from uav4pe_experiments import extract, paths
from uav4pe_experiments.extract import ExtractError, parse_navigation_log

MAP_WITH_TARGET = '\n'.join(['XXXXXXXXXXXXXXXX'] + ['X..............X'] * 6 + ['X..T...........X'] + ['XXXXXXXXXXXXXXXX'])
MAP_WITHOUT_TARGET = MAP_WITH_TARGET.replace('T', 'x')


def _log(body: str) -> str:
    return textwrap.dedent(body).lstrip('\n')


def test_counts_actions_takeoffs_and_last_explored_value():
    text = _log('''
        Using Map: map-16A
        received: Hover in place
        Takeoff in progress...
        Take-off complete!
        received: Explore
        Explored: 12.8 %
        Reached cell [0.25, 0.25, 1.2, 0.0]
        received: 0.25 m front
        received: Land
        Landing...
        received: Stay on ground
        received: Inspect
        Take-off complete!
        Explored: 13.41 %
        ''')
    summary = parse_navigation_log(text)
    assert summary.action_sequence == [1, 2, None, 4, 0, 3]
    assert summary.actions_count == [1, 1, 1, 1, 1]
    assert summary.takeoffs == 2
    assert summary.explored_area == 13.41
    assert summary.target_found == 1  # reached a cell and no map print followed
    assert summary.merged_lines == []


def test_last_printed_map_decides_target_found():
    reached_but_target_still_printed = 'Reached cell [0.5, 0.25, 1.2, 0.0]\n' + MAP_WITH_TARGET + '\n'
    assert parse_navigation_log(reached_but_target_still_printed).target_found == 0
    target_gone = reached_but_target_still_printed + 'Reached cell [1, 1, 1.2, 0.0]\n' + MAP_WITHOUT_TARGET + '\n'
    assert parse_navigation_log(target_gone).target_found == 1
    assert parse_navigation_log(target_gone + MAP_WITH_TARGET).target_found == 0


def test_reading_stops_at_completion_only_after_100_percent():
    text = _log('''
        received: Explore
        Explored: 99.39 %
        Exploration Completed.
        received: Explore
        Explored: 100.0 %
        Exploration Completed.
        received: Explore
        Take-off complete!
        Explored: 100.0 %
        ''')
    summary = parse_navigation_log(text)
    assert summary.action_sequence == [2, 2]
    assert summary.takeoffs == 0
    assert summary.explored_area == 100.0


def test_no_explored_line_keeps_the_integer_zero_like_the_original():
    summary = parse_navigation_log('received: Hover in place\n')
    assert summary.explored_area == 0 and str(summary.explored_area) == '0'


def test_merged_lines_are_reported_with_their_line_numbers_and_missed_like_the_original():
    text = _log('''
        received: Explore
        Moving to un-explored cell: [7, 5]received: Explore
        Explored: 10.26 %received: Inspect
        received: InspectTake-off complete!
        ''')
    summary = parse_navigation_log(text)
    assert summary.merged_lines == [2, 3, 4]
    assert summary.action_sequence == [2, 3]  # the glued commands are not counted (original behaviour)
    assert summary.takeoffs == 0
    assert summary.explored_area == 10.26


def test_a_malformed_explored_line_names_file_and_line():
    with pytest.raises(ExtractError, match=r'run7\.txt:2: malformed "Explored:" line'):
        parse_navigation_log('received: Explore\nExplored: received: Land %\n', source='run7.txt')


def _write_tree(root, files):
    for relpath, (text, mtime) in files.items():
        path = root / 'data' / relpath
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        os.utime(path, (mtime, mtime))


def test_tree_numbering_and_csv_output(tmp_path):
    _write_tree(tmp_path, {
        'simulation/conf1/Exp-22-09-01T10-00-00/map-16A/map-16A_logRun_N0_.txt': ('received: Explore\n', 5),
        'simulation/conf1/Exp-22-09-01T10-00-00/map-16A/map-16A_logRun_N1_.txt': ('received: Land\n', 1),
        # real flights are numbered by modification time, not by name
        'real/conf8/Exp-22-09-08/map-16B/22-09-08T17-00-00.txt': ('received: Hover in place\n', 20),
        'real/conf8/Exp-22-09-08/map-16B/22-09-08T18-00-00.txt': ('received: Inspect\n', 10),
    })
    records = extract.read_legacy_logs(tmp_path)
    rows = [r.to_row() for r in records]
    assert rows == [
        ['real', 'conf8', 'Exp-22-09-08', 'map-16B', '0', '0', '0', '0', '1', '[0, 0, 0, 1, 0]', '[3]'],
        ['real', 'conf8', 'Exp-22-09-08', 'map-16B', '1', '0', '0', '0', '1', '[0, 1, 0, 0, 0]', '[1]'],
        ['simulation', 'conf1', 'Exp-22-09-01T10-00-00', 'map-16A', '0', '0', '0', '0', '1', '[0, 0, 1, 0, 0]',
         '[2]'],
        ['simulation', 'conf1', 'Exp-22-09-01T10-00-00', 'map-16A', '1', '0', '0', '0', '1', '[0, 0, 0, 0, 1]',
         '[4]'],
    ]
    out = tmp_path / 'out' / 'results.csv'
    assert extract.write_csv(records, out) == 4
    assert extract.read_csv_rows(out) == rows
    assert out.read_text().splitlines()[0] == '\t'.join(extract.CSV_COLUMNS)

    # the same tree packed as an archive gives the same rows (mtimes come from the archive members)
    archive = tmp_path / 'logs.tar.gz'
    with tarfile.open(archive, 'w:gz') as tar:
        tar.add(tmp_path / 'data', arcname='data')
    assert [r.to_row() for r in extract.read_legacy_logs(archive)] == rows


def test_a_gap_in_run_numbers_is_an_error(tmp_path):
    _write_tree(tmp_path, {
        'emulation/conf2/Exp-22-09-01T10-00-00/map-16B/map-16B_logRun_N0_.txt': ('', 1),
        'emulation/conf2/Exp-22-09-01T10-00-00/map-16B/map-16B_logRun_N2_.txt': ('', 1),
    })
    with pytest.raises(ExtractError, match=r'map-16B: run logs are not numbered 0\.\.1 \(missing N1\)'):
        extract.read_legacy_logs(tmp_path)


def test_not_a_data_tree(tmp_path):
    with pytest.raises(ExtractError, match='not an original data tree'):
        extract.read_legacy_logs(tmp_path)
    (tmp_path / 'junk.tar.gz').write_text('not an archive')
    with pytest.raises(ExtractError, match='junk.tar.gz: cannot open as a tar archive'):
        extract.read_legacy_logs(tmp_path / 'junk.tar.gz')


def test_csv_reader_names_file_and_line(tmp_path):
    bad = tmp_path / 'bad.csv'
    bad.write_text('\t'.join(extract.CSV_COLUMNS) + '\n' + 'a\tb\n')
    with pytest.raises(ExtractError, match=r'bad.csv:2: 2 TAB-separated cells, expected 11'):
        extract.read_csv_rows(bad)
    bad.write_text('type,conf\n')
    with pytest.raises(ExtractError, match=r'bad.csv:1: header'):
        extract.read_csv_rows(bad)


def test_write_csv_leaves_the_old_file_intact_when_interrupted(tmp_path):
    out = tmp_path / 'results.csv'
    out.write_text('old content\n')

    def failing_records():
        yield extract.RunRecord('simulation', 'conf1', 'Exp-x', 'map-16A', 0, 1, 50.0, 1, 2, [0, 0, 2, 0, 0], [2, 2])
        raise RuntimeError('interrupted')

    with pytest.raises(RuntimeError):
        extract.write_csv(failing_records(), out)
    assert out.read_text() == 'old content\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ['results.csv']


ARCHIVE = paths.legacy_archive()


@pytest.mark.skipif(not ARCHIVE.is_file(), reason='the 2022 navigation logs are not beside the workspace')
def test_reproduces_the_stored_2022_csvs():
    """Emulation and real in full plus a few simulation configurations (the whole set takes ~10 s more)."""
    chosen_sim = {'conf0', 'conf7.2', 'conf12'}
    warnings = []
    records = extract.read_legacy_logs(
        ARCHIVE, warnings.append, include=lambda folder: folder[0] != 'simulation' or folder[1] in chosen_sim)
    stored = {}
    for csv_path in paths.legacy_csvs():
        for cells in extract.read_csv_rows(csv_path):
            if cells[0] != 'simulation' or cells[1] in chosen_sim:
                stored.setdefault(cells[0], []).append(cells)
    assert {k: len(v) for k, v in stored.items()} == {'simulation': 227, 'emulation': 420, 'real': 44}
    for kind, rows in stored.items():
        comparison = extract.compare_rows([r for r in records if r.type == kind], rows)
        assert not comparison.only_stored and not comparison.only_extracted
        if kind == 'real':
            # real flights are ordered by file mtime, lost by the archive: 8 rows carry another run's number
            assert comparison.exact == 36
            assert comparison.renumbered == 8
        else:
            assert comparison.exact == len(rows), comparison.differing[:3]
    assert warnings and all('two log messages on one line' in w for w in warnings)


def test_run_lengths_from_times_txt(tmp_path):
    data = tmp_path / 'data'
    for folder, text in (('simulation/conf8/Exp-22-09-18T17-13-57', 'Experiment start time: x\n'
                          'Experiment  maxRunTime:  360\n'),
                         ('simulation/conf1/Exp-22-08-31T16-12-59', 'Experiment start time: x\n'),
                         ('real/conf8/Exp-22-09-08', None)):
        (data / folder / 'map-16A').mkdir(parents=True)
        if text is not None:
            (data / folder / 'times.txt').write_text(text)
    rows = extract.legacy_run_lengths(tmp_path)
    assert rows == [('real', 'conf8', 'Exp-22-09-08', None, 'no times.txt'),
                    ('simulation', 'conf1', 'Exp-22-08-31T16-12-59', None, 'times.txt without maxRunTime'),
                    ('simulation', 'conf8', 'Exp-22-09-18T17-13-57', 360.0, 'times.txt')]
    out = extract.write_run_lengths(rows, tmp_path / 'lengths.csv')
    assert out.read_text().splitlines()[1:] == [
        'real\tconf8\tExp-22-09-08\t\tno times.txt',
        'simulation\tconf1\tExp-22-08-31T16-12-59\t\ttimes.txt without maxRunTime',
        'simulation\tconf8\tExp-22-09-18T17-13-57\t360\ttimes.txt']


@pytest.mark.skipif(not paths.legacy_archive().is_file(), reason='the 2022 navigation-log archive is not found')
def test_shipped_run_lengths_are_those_of_the_archive(tmp_path):
    from uav4pe_environments import resources
    rows = extract.legacy_run_lengths(paths.legacy_archive())
    derived = extract.write_run_lengths(rows, tmp_path / 'run_lengths.csv').read_text()
    shipped = resources.find('uav4pe_experiments', 'data/uav4pe-2022/run_lengths.csv').read_text()
    assert derived == shipped
    assert [sum(1 for r in rows if r[3] == s) for s in (360.0, 600.0, 720.0, None)] == [1, 11, 14, 35]
