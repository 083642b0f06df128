"""``uav4pe-experiments``: run campaigns, extract the results CSV, analyse, compare and search configurations.

Subcommands (``uav4pe-experiments <cmd> --help`` for the options):

* ``run``      configurations x maps x runs on a local process pool or a Dask cluster, resumable;
* ``extract``  the paper's results CSV from our data folders, or with ``--legacy`` from the 2022 navigation logs;
* ``replay``   the 2022 runs replayed command by command from their navigation logs, compared with the logs;
* ``analyze``  the paper's Tables 4, 5 and A3, success rates, Figures 15 to 19, report.md and report.html;
* ``report``   the same, and with ``--plots`` a picture of every run of a campaign (``runplot``);
* ``compare``  a study of two or more campaigns or CSVs (or one against the 2022 data) with 95 % intervals and
  tests, like with like (same run length);
* ``search``   Optuna search over rewards and discount, writing the best configuration as YAML.

Errors in the input are reported as one line naming the file (and line or key) with exit status 2, before
anything is written: every ``--out`` is checked first (``uav4pe_environments.output_paths``), and files are written
atomically, so a failed command leaves no half-written output.
"""
from __future__ import annotations

import argparse
import datetime
import os
import sys
from pathlib import Path
from typing import List, Optional, Sequence

from uav4pe_environments.output_paths import OutputPathError, check_output_file, check_output_folder

from uav4pe_experiments import extract, paths
from uav4pe_experiments.arguments import OneLineErrorParser, non_negative_int, positive_int, positive_seconds
from uav4pe_experiments.errors import InputError

EXIT_BAD_INPUT = 2
DEFAULT_STUDY_GROUPS = ('conf', 'map', 'type')


class UsageError(Exception):
    """A command-line value that cannot be used (message for people)."""


def _timestamp(now: Optional[datetime.datetime] = None) -> str:
    """The original's folder time stamp, yy-mm-ddTHH-MM-SS."""
    return (now or datetime.datetime.now()).strftime('%y-%m-%dT%H-%M-%S')


def _stderr(message: str) -> None:
    print(message, file=sys.stderr)


# ------------------------------------------------------------------------------------------------ run

def make_backend(workers: Optional[int], scheduler: Optional[str]):
    from uav4pe_experiments import backends
    return backends.make_backend(workers, scheduler)


def progress_printer(quiet: bool, description: str):
    """A tqdm bar fed by CampaignProgress: runs present, ETA, running success rate, failures."""
    from tqdm import tqdm
    state = {}

    def update(progress) -> None:
        bar = state.get('bar')
        if bar is None:
            bar = state['bar'] = tqdm(total=progress.total, initial=progress.already_done, desc=description,
                                      unit=' runs', file=sys.stderr, disable=quiet, dynamic_ncols=True,
                                      smoothing=0.05)
        bar.n = progress.present
        postfix = f'success {100.0 * progress.success_rate:.1f} %'
        if progress.failed:
            postfix += f', {progress.failed} failed'
        bar.set_postfix_str(postfix, refresh=False)
        bar.refresh()

    def close() -> None:
        if 'bar' in state:
            state['bar'].close()
    return update, close


def cmd_run(args: argparse.Namespace) -> int:
    from uav4pe_experiments import campaign
    if args.resume is not None:
        if args.conf or args.navigation:
            raise UsageError('run: --resume continues a campaign as planned; do not give --conf or --navigation '
                             'with it')
        manifest = campaign.load_manifest(Path(args.resume) if args.resume else Path(args.out))
        campaign.mode_spec(manifest.mode)
        check_output_folder(manifest.root, '--resume')
        backend = make_backend(args.workers, args.scheduler)
    else:
        if not args.conf:
            raise UsageError('run: give --conf NAME|FILE ... (or all), or --resume')
        campaign.mode_spec(args.mode)
        check_output_folder(args.out)
        backend = make_backend(args.workers, args.scheduler)  # before any folder is made: a bad address leaves none
        try:
            manifest = campaign.plan_campaign(Path(args.out), args.conf, args.maps, args.runs, args.mode,
                                              args.seed, args.max_run_time, datetime.datetime.now(),
                                              navigation=args.navigation or campaign.DEFAULT_NAVIGATION,
                                              vision=args.vision)
        except BaseException:
            backend.close(cancel=True)
            raise

    try:
        lock = campaign.CampaignLock(manifest.path).acquire()  # a second process on this campaign stops here
    except BaseException:
        backend.close(cancel=True)
        raise
    try:
        print(f'campaign {manifest.path}: {len(manifest.confs)} configuration(s) x {len(manifest.maps)} map(s) x '
              f'{manifest.runs} run(s) = {manifest.total_runs} runs, mode {manifest.mode}, seed {manifest.base_seed}, '
              f'navigation {manifest.navigation}, vision {"on" if manifest.vision else "off"}', file=sys.stderr)
        update, close = progress_printer(args.quiet, 'runs')
        try:
            progress = campaign.run_campaign(manifest, backend, update, lock=False)
        except KeyboardInterrupt:
            close()
            _stderr(f'interrupted; results so far are kept. Continue with: uav4pe-experiments run --resume '
                    f'{manifest.path}')
            return 130
        close()
    finally:
        lock.release()
    now_part = f'{progress.done} run now in {progress.elapsed_s:.1f} s'
    if progress.done and progress.elapsed_s > 0:
        now_part += f', {progress.done / progress.elapsed_s:.2f} runs/s'
    print(f'{progress.present} of {progress.total} runs present ({now_part}); success rate '
          f'{100.0 * progress.success_rate:.1f} %; data in {manifest.root}')
    if progress.failed:
        for message in progress.errors[:5]:
            _stderr(f'failed run: {message}')
        _stderr(f'{progress.failed} run(s) failed (see *_error.txt); retry them with --resume {manifest.path}')
        return 1
    return 0


# ------------------------------------------------------------------------------------------------ extract

def cmd_extract(args: argparse.Namespace) -> int:
    if args.legacy is not None:
        return _extract_legacy(args)
    if not args.data:
        raise UsageError('extract: give one or more data folders, or --legacy [ARCHIVE]')
    if args.out:
        check_output_file(args.out, allow_folder=True)
    records = []
    for folder in args.data:
        records.extend(extract.read_campaign_results(Path(folder)))
    out = Path(args.out) if args.out else Path(f'planetExpGlobalResults-{_timestamp()}.csv')
    if out.is_dir():
        out = out / f'planetExpGlobalResults-{_timestamp()}.csv'
    count = extract.write_csv(records, out, extract.EXTRA_COLUMNS)
    print(f'{count} rows -> {out}')
    return 0


def _extract_legacy(args: argparse.Namespace) -> int:
    source = Path(args.legacy) if args.legacy else paths.legacy_archive()
    warnings: List[str] = []
    if not source.exists():
        raise UsageError(f'{source}: no such file or folder')
    check_output_folder(args.out or '.')
    from tqdm import tqdm
    with tqdm(desc='navigation logs', unit=' logs', file=sys.stderr, disable=args.quiet, leave=False) as bar:
        records = extract.read_legacy_logs(source, warnings.append, on_log=lambda name: bar.update())
    shown = warnings if args.verbose else warnings[:3]
    for warning in shown:
        _stderr(f'warning: {warning}')
    if len(warnings) > len(shown):
        _stderr(f'warning: {len(warnings) - len(shown)} more lines with two glued log messages (--verbose lists '
                f'them); the original post-processing missed them too')
    out_dir = Path(args.out) if args.out else Path('.')
    stamp = _timestamp()
    stored = {}
    compare_dir = Path(args.compare_with) if args.compare_with else (source.parent if source.is_file() else source)
    for csv_path in sorted(compare_dir.glob('*planetExpGlobalResults-*.csv')):
        if csv_path.parent.resolve() == out_dir.resolve() and stamp in csv_path.name:
            continue
        rows = extract.read_csv_rows(csv_path)
        if rows:
            stored[rows[0][0]] = (csv_path, rows)
    for kind in extract.EXPERIMENT_TYPES:
        chosen = [r for r in records if r.type == kind]
        if not chosen:
            continue
        out = out_dir / f'{kind}_planetExpGlobalResults-{stamp}.csv'
        count = extract.write_csv(chosen, out)
        line = f'{kind}: {count} rows -> {out}'
        if kind in stored:
            csv_path, rows = stored[kind]
            result = extract.compare_rows(chosen, rows)
            line += (f'; {result.exact} of {result.stored} stored rows of {csv_path.name} match exactly')
            if result.renumbered:
                line += f', {result.renumbered} more only carry another run number (file order)'
            other = len(result.differing) - result.renumbered
            if other:
                line += f', {other} differ'
            if result.only_stored or result.only_extracted:
                line += f', {len(result.only_stored)} missing, {len(result.only_extracted)} extra'
            if args.verbose:
                for key, columns in result.differing:
                    _stderr(f'  differs: {"/".join(key)}: {", ".join(columns)}')
        print(line)
    return 0


# ------------------------------------------------------------------------------------------------ replay

def cmd_replay(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from uav4pe_experiments import navlog, replay
    if args.window is not None and args.timing != 'log-order':
        raise UsageError('replay: --window applies only with --timing log-order')
    if args.first_gap is not None and args.timing != 'grid':
        raise UsageError('replay: --first-gap applies only with --timing grid (log-order fits nothing)')
    if args.members and args.timing != 'log-order':
        raise UsageError('replay: --members applies only with --timing log-order')
    first_gap = args.first_gap or 'fit'
    logs = args.logs or [str(paths.legacy_archive())]
    out = check_output_folder(args.out) if args.out else Path(f'replay-{_timestamp()}')
    navigation = args.navigation or 'navigation_as_run'
    from uav4pe_navigation.config import ConfigError, load_navigation_config
    try:
        load_navigation_config(navigation)
    except ConfigError as exc:
        raise UsageError(f'--navigation: {exc}')

    def sources():
        return navlog.iter_log_sources(logs, args.select)

    first = sources()
    next_source = next(first, None)  # a missing path or unreadable archive fails here, before any output
    if next_source is None:
        raise UsageError(f'replay: no navigation logs in {", ".join(logs)}'
                         + (f' matching {args.select!r}' if args.select else ''))

    def first_pass():
        yield next_source
        yield from first

    with tqdm(desc='reading logs', unit=' logs', file=sys.stderr, disable=args.quiet, leave=False) as reading, \
            tqdm(desc='replaying', unit=' runs', file=sys.stderr, disable=args.quiet, leave=False) as replaying:
        def on_run(comparison) -> None:
            replaying.update()
            if args.verbose:
                d = comparison.divergence
                tqdm.write(f'{comparison.source}: every command {comparison.every_command_within}, final '
                           f'{comparison.logged_final} vs {comparison.replayed_final} cells'
                           + ('' if d is None else f', first divergence at command {d.command} ({d.what})'),
                           file=sys.stderr)
        summary = replay.replay_logs(first_pass(), out, navigation, on_skip=lambda line: tqdm.write(
            f'skipped: {line}', file=sys.stderr), on_run=on_run, on_read=lambda name: reading.update(),
            sources_again=sources, first_gap=first_gap, workers=args.workers, timing=args.timing,
            window_s=args.window, members=args.members, seed=args.seed)
    for key, counts in summary.groups(('type',)) + summary.groups(('type', 'conf')):
        print(f'{"/".join(key)}: {counts["runs"]} runs, every command within one cell {counts["every_command_within"]}'
              f' ({counts["every_command_within_pct"]:.0f} %), final within one cell {counts["final_within"]} '
              f'({counts["final_within_pct"]:.0f} %)')
    for kind, c in sorted(summary.released().items()):
        print(f'{kind}: commands placed where the log received them {c["aligned"]}, at their window\'s start (our '
              f'navigation ahead) {c["ahead"]}, at its end (behind) {c["behind"]}')
    for kind, sides in sorted(summary.takeoff_rules().items()):
        (logged, logged_n), (ours, ours_n) = sides['2022'], sides['replay']
        if logged_n or ours_n:
            print(f'{kind}: after a take-off, the next cell as the as-run strategy gives from the first: 2022 {logged} '
                  f'of {logged_n}, the replay {ours} of {ours_n}')
    if first_gap == 'fit' and args.timing == 'grid':
        for key, counts in summary.groups(('type',)):
            print(f'{key[0]}: after the fitted commands (1 to {replay.FIT_COMMANDS}) within one cell at every command '
                  f'{counts["after_fit_within"]} ({counts["after_fit_within_pct"]:.0f} %)')
    for row in summary.agreement():
        ours = '' if row['replay_within_pct'] is None else f'; the replay matches {row["replay_within_pct"]:.1f} % of them'
        print(f'{row["type"]}: 2022 against itself, {row["pairs"]} pairs sharing {row["shared_commands"]} commands, '
              f'{row["pairs_within_pct"]:.1f} % within one cell at every shared command{ours}')
    for row in summary.ensembles():
        print(f'{row["type"]}: {row["runs"]} runs replayed {row["members"] // row["runs"]} more times with the timing '
              f'the logs do not record drawn (seed {args.seed}): members match the log {row["members_within_pct"]:.1f} '
              f'%, agree with each other {row["pairs_within_pct"]:.1f} % (ceiling {row["ceiling_pct"]:.1f} %); the '
              f'replay matches {row["replay_within_pct"]:.1f} %, the replay or a member {row["any_within_pct"]:.1f} %; '
              f'at the end: members {row["members_final_within_pct"]:.1f} % (ceiling {row["final_ceiling_pct"]:.1f} %), '
              f'the replay {row["replay_final_within_pct"]:.1f} %')
    print(f'{len(summary.comparisons)} runs replayed, {len(summary.skipped)} logs skipped; per-run comparisons and '
          f'the summary (summary.md, summary.json) in {out}')
    return EXIT_BAD_INPUT if summary.skipped else 0


# ------------------------------------------------------------------------------------------------ analyze

def _load_tables(inputs: Sequence[str]):
    """Results CSVs, or campaign data folders (extracted on the fly to a frame)."""
    from uav4pe_experiments import analyze
    csvs, folders = [], []
    for item in inputs:
        (folders if Path(item).is_dir() else csvs).append(Path(item))
    frames = []
    if csvs:
        frames.append(analyze.load_results(csvs))
    for folder in folders:
        frames.append(analyze.frame_from_records(extract.read_campaign_results(folder), str(folder)))
    import pandas as pd
    return pd.concat(frames, ignore_index=True)


def cmd_analyze(args: argparse.Namespace) -> int:
    from uav4pe_experiments import analyze, report
    inputs = args.inputs or [str(p) for p in paths.legacy_csvs()]
    if not inputs:
        raise UsageError('analyze: give one or more results CSVs (no 2022 CSVs found beside the workspace)')
    out = check_output_folder(args.out) if args.out else Path(f'analysis-{_timestamp()}')
    data = _load_tables(inputs)
    run_plots = _plot_runs(inputs, out / 'runs', args.quiet) if getattr(args, 'plots', False) else []
    path = report.analysis_report(data, inputs, out)
    stats = analyze.summary(data)
    print(f'{stats.rows} rows, {stats.analysed} analysed, {stats.successful_without_baseline} successful '
          f'without conf0 ({stats.successful_all} with), {stats.partially_successful} partially successful')
    print('Table 4:')
    print(analyze.table4(data).round(2).to_string())
    if run_plots:
        print(f'{len(run_plots)} run pictures -> {out / "runs"}')
    print(f'report -> {path} and {path.with_suffix(".html")}')
    return 0


def _plot_runs(inputs: Sequence[str], out: Path, quiet: bool) -> List[Path]:
    """One picture per run of the campaign folders among ``inputs`` (``runplot``), under ``out`` as in the
    campaign (``<type>/<conf>/Exp-.../<map>/<map>_logRun_N<k>_plot.png``)."""
    from tqdm import tqdm

    from uav4pe_experiments import runplot
    results = []
    for item in inputs:
        folder = Path(item)
        if folder.is_dir():
            results += [(folder, path) for path in sorted(folder.rglob('*' + extract.RESULT_SUFFIX))]
    if not results:
        raise UsageError('--plots: no campaign data folder among the inputs (a CSV holds no event logs)')
    written = []
    for folder, path in tqdm(results, desc='run pictures', unit=' runs', file=sys.stderr, disable=quiet):
        target = out / folder.resolve().name / runplot.default_plot_path(path.relative_to(folder))
        written.append(runplot.plot_run(path, target, grid_map=_campaign_map(path)))
    return written


def _campaign_map(result_path: Path):
    """The map file of a campaign run on a user's own map: the campaign's copy (``inputs-*/<map>.map`` in the
    campaign root above the result), else the file it came from; None for a shipped map."""
    import json
    try:
        run = json.loads(result_path.read_text(encoding='utf-8')).get('run', {})
    except (OSError, ValueError):
        return None  # runplot.read_run reports the file
    if not run.get('map_file'):
        return None
    for folder in result_path.parents:
        copies = sorted(folder.glob(f'inputs-*/{run["map_name"]}.map'))
        if copies:
            return copies[-1]
    return run['map_file']


def _side_label(item: str) -> str:
    path = Path(item)
    return path.stem if path.suffix.lower() in ('.csv', '.tsv') else (path.resolve().name or str(path))


def cmd_compare(args: argparse.Namespace) -> int:
    from uav4pe_experiments import analyze, compare
    out = check_output_folder(args.out) if args.out else Path(f'comparison-{_timestamp()}')
    if args.labels and len(args.labels) != len(args.inputs):
        raise UsageError(f'compare: --labels gives {len(args.labels)} labels for {len(args.inputs)} inputs')
    sides = []
    baseline = args.baseline
    if baseline is None and len(args.inputs) == 1:
        baseline = [str(p) for p in paths.legacy_csvs()]
        if not baseline:
            raise UsageError('compare: give two or more inputs (the 2022 CSVs to compare one input with were not '
                             'found)')
    if baseline:
        old = _load_tables(baseline)
        if args.baseline_type != 'all':
            old = old[old['type'] == args.baseline_type]
        sides.append(compare.Side('2022' if args.baseline is None else 'baseline', analyze.analysed(old), baseline))
    labels = args.labels or [_side_label(item) for item in args.inputs]
    for item, label in zip(args.inputs, labels):
        sides.append(compare.Side(label, _load_tables([item]), [item]))
    if args.maps:
        from uav4pe_experiments import campaign
        names = campaign.resolve_maps(args.maps)
        sides = [compare.Side(s.label, s.data[s.data['map'].isin(names)], s.sources) for s in sides]
    path = compare.comparison_report(sides, out, by=args.by)
    print(f'report -> {path} and {path.with_suffix(".html")}')
    return 0


def cmd_notebook(args: argparse.Namespace) -> int:
    from uav4pe_experiments import notebook
    check_output_file(args.out)
    notebook.run_notebook(args.inputs, args.out)
    print(f'{notebook.notebook_path()} executed -> {args.out}')
    return 0


# ------------------------------------------------------------------------------------------------ parser

def build_parser() -> argparse.ArgumentParser:
    parser = OneLineErrorParser(prog='uav4pe-experiments', description=__doc__.split('\n')[0])
    sub = parser.add_subparsers(dest='command', required=True)

    p = sub.add_parser('run', help='run configurations x maps x runs (local pool or Dask), resumable')
    p.add_argument('--conf', nargs='+', metavar='NAME|FILE', help="shipped configuration names, YAML/INI files, "
                   "or 'all' (every shipped configuration)")
    p.add_argument('--maps', nargs='+', default=['all'], help="map names, .map files or 'all' (default: the four "
                   "published maps)")
    p.add_argument('--runs', type=positive_int, default=12,
                   help='repetitions per configuration and map (default 12)')
    p.add_argument('--mode', default='sim', help='sim (headless simulator, default), sim-vision (headless, camera '
                   'and vision detector in the loop: sim with --vision), ros-sim or emulation')
    p.add_argument('--vision', action='store_true', help='the camera and the vision detector find the target, in '
                   'any mode (default: reaching the target cell finds it); recorded in the manifest')
    p.add_argument('--max-run-time', type=positive_seconds, metavar='S',
                   help="seconds of mission time per run (default: each configuration's longest max_run_time_s)")
    p.add_argument('--seed', type=non_negative_int, default=0,
                   help='base seed, >= 0; run seeds derive from (seed, conf, map, run)')
    p.add_argument('--navigation', metavar='PRESET|FILE',
                   help='navigation settings: a shipped preset (navigation, the default: the published behaviour; '
                        'navigation_as_run: the 2022 runs) or a YAML file; recorded in the manifest')
    p.add_argument('--workers', type=positive_int, help='local worker processes (default: the number of CPUs)')
    p.add_argument('--scheduler', metavar='tcp://HOST:PORT', help='run on this Dask distributed scheduler')
    p.add_argument('--out', default='data', help='data root (default ./data): <out>/<type>/<conf>/Exp-<time>/')
    p.add_argument('--resume', nargs='?', const='', metavar='MANIFEST',
                   help='continue an interrupted campaign (its campaign-*.json, default the newest in --out)')
    p.add_argument('--quiet', action='store_true', help='no progress bar')
    p.set_defaults(func=cmd_run)

    p = sub.add_parser('extract', help='results CSV (Table 3 columns) from data folders or the 2022 logs')
    p.add_argument('data', nargs='*', help='campaign data folders written by run (any level below data/)')
    p.add_argument('--legacy', nargs='?', const='', default=None, metavar='ARCHIVE',
                   help='read the original navigation logs (.tar.gz or unpacked data/ tree; default: the 2022 '
                        'archive beside the workspace) and write one CSV per type')
    p.add_argument('--compare-with', metavar='DIR',
                   help='folder holding stored *planetExpGlobalResults-*.csv to count matching rows against '
                        '(default: beside the archive)')
    p.add_argument('--out', help='output CSV (or folder; with --legacy: the output folder)')
    p.add_argument('--verbose', action='store_true', help='list every warning and every differing row')
    p.add_argument('--quiet', action='store_true', help='no progress bar')
    p.set_defaults(func=cmd_extract)

    p = sub.add_parser('replay', help='replay 2022 runs command by command from their navigation logs and '
                                      'compare with the logs')
    p.add_argument('logs', nargs='*', metavar='LOG', help='navigation logs (.txt, .txt.gz), folders of them, or the '
                   '2022 archive (.tar.gz; the default: the archive beside the workspace)')
    p.add_argument('--select', metavar='GLOB', help="only logs whose name matches (e.g. '*simulation/conf7.1/*')")
    p.add_argument('--navigation', metavar='PRESET|FILE',
                   help='navigation settings to replay with (default navigation_as_run, the 2022 behaviour)')
    p.add_argument('--out', help='output folder (default replay-<time stamp>): runs/<...>.json per run, summary.md '
                                 'and summary.json')
    p.add_argument('--first-gap', choices=('fit', 'estimate'), default=None,
                   help="with --timing grid: the first command's lead over the second, which the logs do not "
                        "time: 'fit' (default) "
                        "per run, the lead whose replay is closest to the log's explored cells at the next 8 "
                        "commands; 'estimate' from the first command's steps alone (else the folder's median)")
    p.add_argument('--timing', choices=('log-order', 'grid'), default='log-order',
                   help="when the commands reach the navigation: 'log-order' (default) each command where the log "
                        "received it among the navigation's steps, within --window of the grid (nothing fitted); "
                        "'grid' the planner's 10 s grid, the first command's lead by --first-gap")
    p.add_argument('--window', type=positive_seconds, default=None, metavar='SECONDS',
                   help='with --timing log-order: how far from the grid a command may move (default 2 s)')
    p.add_argument('--members', type=non_negative_int, default=0, metavar='K',
                   help='with --timing log-order: replay each run K more times, each drawing the timing the log '
                        'does not record (spar\'s timer phase, each goal\'s latency, when in its step each command '
                        'came), and report how much the log decides (summary section "How much the log decides"; '
                        'default 0: none)')
    p.add_argument('--seed', type=non_negative_int, default=0, help='seed of the --members draws (default 0)')
    p.add_argument('--workers', type=positive_int, default=1, help='worker processes (default 1)')
    p.add_argument('--verbose', action='store_true', help='one line per replayed run')
    p.add_argument('--quiet', action='store_true', help='no progress bar')
    p.set_defaults(func=cmd_replay)

    for name, text in (('analyze', "the paper's tables and figures, report.md and report.html"),
                       ('report', 'the same as analyze; with --plots also a picture of every run of a campaign')):
        p = sub.add_parser(name, help=text)
        p.add_argument('inputs', nargs='*', help='results CSVs or campaign data folders (default: the 2022 CSVs)')
        p.add_argument('--out', help='report folder (default analysis-<time stamp>)')
        p.add_argument('--plots', action='store_true', help='draw every run of the campaign folders (map, path, '
                       'belief, actions, battery, explored %%) into <out>/runs/')
        p.add_argument('--quiet', action='store_true', help='no progress bar')
        p.set_defaults(func=cmd_analyze)

    p = sub.add_parser('compare', help='a study of two or more campaigns or CSVs (one alone: against 2022), '
                                       'with 95 %% intervals and tests')
    p.add_argument('inputs', nargs='+', help='campaign data folders or results CSVs, one side each (the first '
                   'is the reference); a single input is compared with the 2022 data')
    p.add_argument('--labels', nargs='+', help='names of the inputs in the report (default: folder/file names)')
    p.add_argument('--baseline', nargs='+', help='CSVs or folders of a reference side put before the inputs '
                   '(default with one input: the 2022 CSVs)')
    p.add_argument('--baseline-type', default='simulation', choices=extract.EXPERIMENT_TYPES + ('all',),
                   help="rows of the baseline to compare with (default simulation; 'all' for every type)")
    p.add_argument('--maps', nargs='+', metavar='NAME|FILE', help='compare only the runs on these maps (names or '
                   '.map files)')
    p.add_argument('--by', nargs='+', default=list(DEFAULT_STUDY_GROUPS), metavar='COLUMN',
                   help='group columns (default: conf map type; also mode, navigation, vision, mapFile); the '
                        'run length is always one')
    p.add_argument('--out', help='report folder (default comparison-<time stamp>)')
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser('notebook', help="run the paper-analysis notebook headless on results CSVs")
    p.add_argument('inputs', nargs='*', help='results CSVs (default: the 2022 CSVs)')
    p.add_argument('--out', default='uav4pe_analysis.executed.ipynb', help='the executed notebook (default '
                   'uav4pe_analysis.executed.ipynb)')
    p.set_defaults(func=cmd_notebook)

    from uav4pe_experiments import search
    search.add_search_parser(sub)

    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (InputError, UsageError, OutputPathError) as exc:
        _stderr(f'uav4pe-experiments {args.command}: error: {exc}')
        return EXIT_BAD_INPUT
    except OSError as exc:  # a file or folder that went away or filled up while the command ran
        where = exc.filename or ''
        _stderr(f'uav4pe-experiments {args.command}: error: {where}{": " if where else ""}{exc.strerror or exc}')
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        _stderr(f'uav4pe-experiments {args.command}: interrupted')
        return 130


if __name__ == '__main__':
    sys.exit(main())
