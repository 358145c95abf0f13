"""``hip-mehl``: make-bag, replay, node, report, wear-rate, sweep, study clearance,
bag info|echo|export|repair, bridge."""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

from hip_mehl_ros.env import ensure_ros_environment
from hip_mehl_ros.errors import HipMehlError
from hip_mehl_ros.session import interruptible, ros_session, spin_for, spin_until_interrupted
from solver import ALGORITHMS, SolverError
from solver.gait import SOURCES

DRAIN_S = 0.5
"""Spin this long (s) after a live node stops, so that a recorder takes the last answers."""
RECORDER_TIMEOUT = 30.0
"""s for the recording process to subscribe to every output of the node."""


GRID_HELP = (
    'n_theta x n_phi nodes, rim included, uniform (41x41) or graded into the loaded band '
    '(41x41:graded=3, spacing 3x finer in the band than far outside it)'
)


FOXGLOVE: dict[str, Any] = {
    'type': int,
    'nargs': '?',
    'const': 8765,
    'default': None,
    'metavar': 'PORT',
    'help': 'serve the live view (cup in 3-D, pressure image, summary) over a Foxglove '
    'WebSocket on 127.0.0.1:PORT (default 8765; 0: any free port)',
}


def parse_grid(text: str) -> dict[str, Any]:
    """``NxM`` or ``NxM:graded=R`` as solver parameters (n_theta, n_phi, grid_grading)."""
    allowed = 'NxM (e.g. 41x41) or NxM:graded=R (e.g. 41x41:graded=3, 1 <= R <= 20)'
    size, _, grading = text.strip().lower().partition(':')
    try:
        a, b = (int(x) for x in size.split('x'))
    except ValueError:
        msg = f'grid {text!r}: the size must look like {allowed}'
        raise argparse.ArgumentTypeError(msg) from None
    if a < 5 or b < 5:
        msg = f'grid {text!r}: at least 5 nodes a side (rim included)'
        raise argparse.ArgumentTypeError(msg)
    out: dict[str, Any] = {'n_theta': a, 'n_phi': b, 'grid_grading': 1.0}
    if grading:
        key, _, value = grading.partition('=')
        try:
            ratio = float(value)
        except ValueError:
            ratio = float('nan')
        if key != 'graded' or not 1.0 <= ratio <= 20.0:
            msg = f'grid {text!r}: after the size, allowed is :graded=R with 1 <= R <= 20'
            raise argparse.ArgumentTypeError(msg)
        out['grid_grading'] = ratio
    return out


def _params(values: list[str], solver_only: bool = False) -> dict[str, Any]:
    """``name=value`` pairs; values parsed as JSON where they can be (numbers, true), in the
    type the node declares for each name. A name the node (or, with ``solver_only``, the
    solver) does not know is refused with the closest known names."""
    from hip_mehl_ros.node import DECLARED, as_declared, unknown_parameter
    from solver import Parameters

    known = sorted(Parameters().to_dict() if solver_only else DECLARED)
    out: dict[str, Any] = {}
    for item in values:
        name, sep, raw = item.partition('=')
        if not sep:
            msg = f'--param expects name=value, got {item!r}'
            raise HipMehlError(msg)
        if name not in known:
            what = 'solver' if solver_only else 'node or solver'
            msg = f'--param {unknown_parameter(name, known, what)}'
            raise HipMehlError(msg)
        try:
            out[name] = json.loads(raw)
        except json.JSONDecodeError:
            out[name] = raw
        out[name] = as_declared(name, out[name])
    return out


SOLVER_PARAM: dict[str, Any] = {
    'action': 'append',
    'default': [],
    'metavar': 'NAME=VALUE',
    'help': 'any solver parameter, repeatable',
}


START_STATE: dict[str, Any] = {
    'type': Path,
    'default': None,
    'metavar': 'FILE',
    'help': 'start from a state saved by hip-mehl periodic --save-state (the walking state) '
    'instead of from rest; the solver parameters must be the ones it was saved with',
}


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='hip-mehl', description=__doc__)
    sub = p.add_subparsers(dest='command', required=True)

    mb = sub.add_parser('make-bag', help='write an input bag from gait data')
    mb.add_argument('--source', choices=SOURCES, default='opensim-subject01')
    mb.add_argument('--cycles', type=int, default=1)
    mb.add_argument(
        '--rate', type=int, default=70, help='samples per cycle (default 70, the paper)'
    )
    mb.add_argument('--period', type=float, default=None, help='cycle period, s')
    mb.add_argument('--side', choices=('right', 'left'), default='right')
    mb.add_argument(
        '--load',
        choices=('subject01', 'iso14242'),
        default='subject01',
        help='load paired with opensim-normal',
    )
    mb.add_argument('--csv', type=Path, help='the user file for --source csv')
    mb.add_argument('--columns', default='', help='quantity=column,... for --source csv')
    mb.add_argument('--load-unit', choices=('N', '%BW'), default='N')
    mb.add_argument('--body-weight', type=float, default=None, help='N, with --load-unit %%BW')
    mb.add_argument('--angle-unit', choices=('deg', 'rad'), default='deg')
    mb.add_argument('--time-unit', choices=('s', 'ms'), default='s')
    mb.add_argument('--axes', default='x,y,z', help='hip axes from file axes, e.g. -z,x,y')
    mb.add_argument('--out', type=Path, default=None)

    rp = sub.add_parser('replay', help='replay a bag through the node and record the results')
    rp.add_argument('bag', type=Path)
    rp.add_argument(
        '--out', type=Path, default=None, help='results dir (default results/<bag>-<time>)'
    )
    rp.add_argument('--grid', type=parse_grid, default=None, help=GRID_HELP)
    rp.add_argument('--algorithm', choices=ALGORITHMS, default=None)
    rp.add_argument(
        '--param',
        action='append',
        default=[],
        metavar='NAME=VALUE',
        help='any node or solver parameter, repeatable',
    )
    rp.add_argument('--quiet', action='store_true', help='no progress lines')
    rp.add_argument('--foxglove', **FOXGLOVE)
    rp.add_argument(
        '--resume',
        type=Path,
        default=None,
        metavar='CHECKPOINT',
        help='continue a stopped or killed replay from its checkpoint (--param checkpoint=...), '
        'skipping the samples it solved',
    )
    rp.add_argument('--start-state', **START_STATE)
    rp.add_argument(
        '--rate',
        default=None,
        metavar='X',
        help='play the bag at X times its recorded speed (1: as recorded, to watch it live); '
        'default: as fast as the node answers',
    )

    nd = sub.add_parser('node', help='run the node alone, for live data')
    nd.add_argument('--grid', type=parse_grid, default=None, help=GRID_HELP)
    nd.add_argument('--param', action='append', default=[], metavar='NAME=VALUE')
    nd.add_argument('--foxglove', **FOXGLOVE)
    nd.add_argument('--record', type=Path, default=None, help='also record inputs and outputs here')
    nd.add_argument(
        '--checkpoint',
        type=Path,
        default=None,
        help='continue from this file if it exists; write it every checkpoint_every steps and on '
        'stop',
    )
    nd.add_argument('--start-state', **START_STATE)

    rep = sub.add_parser('report', help='figures and an HTML page of a results bag or a sweep')
    rep.add_argument('results', type=Path)
    rep.add_argument('--out', type=Path, default=None, help='default <results>/report')

    wr = sub.add_parser(
        'wear-rate', help='annual wear of a gait bag walked in bouts and rests (run-in table)'
    )
    wr.add_argument('bag', type=Path, help='an input bag; its first gait cycle is used')
    wr.add_argument(
        '--profile',
        type=Path,
        default=None,
        help='activity profile: .toml (binned) or .csv (cycles,rest_s per bout); '
        'default Orendurff et al. 2008',
    )
    wr.add_argument('--cycles-per-year', type=float, default=1e6, help='default 1e6 (eq. (44))')
    wr.add_argument('--json', action='store_true', help='machine-readable result on stdout')
    wr.add_argument(
        '--grid', type=parse_grid, default=None, help=GRID_HELP + '; default 41x41:graded=2'
    )
    wr.add_argument('--substeps', type=int, default=None, help='backward-Euler steps per sample')
    wr.add_argument('--param', **SOLVER_PARAM)
    wr.add_argument('--cycles', type=int, default=8, help='cycles after each rest (default 8)')
    wr.add_argument(
        '--body-weight',
        type=float,
        default=None,
        help='N, for the standing load of a rest (default subject01, 712 N)',
    )
    wr.add_argument('--no-check', action='store_true', help='no coarser-grid discretisation bar')
    wr.add_argument(
        '--cache', type=Path, default=None, help='default $HIP_MEHL_CACHE or ~/.cache/hip-mehl'
    )
    wr.add_argument(
        '--out',
        type=Path,
        default=None,
        help='the PNG (default results/wear-rate/<bag>-run-in.png)',
    )
    wr.add_argument('--quiet', action='store_true', help='no progress lines')

    pe = sub.add_parser(
        'periodic', help='the periodic state of continuous walking of a gait bag, solved for'
    )
    pe.add_argument('bag', type=Path, help='an input bag; its first gait cycle is used')
    pe.add_argument(
        '--grid', type=parse_grid, default=None, help=GRID_HELP + "; default the node's"
    )
    pe.add_argument('--param', **SOLVER_PARAM)
    pe.add_argument('--max-cycles', type=int, default=40, help='most cycles played (default 40)')
    pe.add_argument(
        '--tol',
        type=float,
        default=2e-3,
        help='the wear of the last 3 cycles within this of their mean (default 2e-3)',
    )
    pe.add_argument('--json', action='store_true', help='machine-readable result on stdout')
    pe.add_argument(
        '--save-state',
        type=Path,
        default=None,
        metavar='FILE',
        help='write the periodic state for hip-mehl node/replay --start-state',
    )
    pe.add_argument('--quiet', action='store_true', help='no progress lines')

    sw = sub.add_parser('sweep', help='a design or patient sweep of solver cases on Dask')
    sw.add_argument('spec', type=Path, help='the sweep spec (TOML), e.g. sweeps/clearance.toml')
    sw.add_argument(
        '--scheduler', default=None, help='a Dask scheduler address (default: a LocalCluster)'
    )
    sw.add_argument(
        '--workers', type=int, default=None, help='LocalCluster workers (default: cores)'
    )
    sw.add_argument('--quiet', action='store_true', help='no progress lines')

    st = sub.add_parser('study', help="the paper's studies")
    ssub = st.add_subparsers(dest='study', required=True)
    sc = ssub.add_parser('clearance', help='eq. (45) for c = 80, 100, 120, 140 um (Figs. 21-22)')
    sc.add_argument('--grid', type=int, default=61, help='nodes a side, odd (default 61)')
    sc.add_argument('--steps', type=int, default=20, help='time steps of the ramp (default 20)')
    sc.add_argument('--out', type=Path, default=Path('results/clearance'))

    bg = sub.add_parser('bag', help='inspect a bag')
    bsub = bg.add_subparsers(dest='bag_command', required=True)
    bi = bsub.add_parser('info', help='topics, types, counts, time range, metadata')
    bi.add_argument('bag', type=Path)
    bi.add_argument('--json', action='store_true')
    be = bsub.add_parser('echo', help='messages of one topic')
    be.add_argument('bag', type=Path)
    be.add_argument('topic')
    be.add_argument('-n', '--limit', type=int, default=None)
    be.add_argument('--no-arr', action='store_true', help='show arrays as <type[size]>')
    bx = bsub.add_parser('export', help='time series (and fields) of a results bag to .npz')
    bx.add_argument('bag', type=Path)
    bx.add_argument('--out', type=Path, required=True, help='the .npz file to write')
    bx.add_argument('--fields', action='store_true', help='also the pressure, film and wear grids')
    bp = bsub.add_parser('repair', help='recover a bag whose recording process was killed')
    bp.add_argument('bag', type=Path)
    bp.add_argument('--out', type=Path, default=None, help='default: <bag>-repaired')

    br = sub.add_parser('bridge', help='publish an implant data stream (CSV lines) as topics')
    br.add_argument(
        'file', nargs='?', type=Path, help='replay a file at its own timestamps (default: stdin)'
    )
    br.add_argument(
        '--speed', type=float, default=1.0, help='file replay speed; 0 = as fast as possible'
    )
    br.add_argument(
        '--epoch', type=float, default=0.0, help='seconds added to the stream time for stamps'
    )
    br.add_argument(
        '--subscribers',
        type=int,
        default=1,
        help='wait for this many subscribers before the first sample (a node with --record is 2)',
    )
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return _run(args)
    except (HipMehlError, SolverError) as exc:
        print(f'hip-mehl {args.command}: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'hip-mehl {args.command}: interrupted', file=sys.stderr)
        return 130


def _run(args: argparse.Namespace) -> int:
    ensure_ros_environment()
    if args.command == 'make-bag':
        return _make_bag(args)
    if args.command == 'replay':
        from hip_mehl_ros.replay import replay

        overrides = _params(args.param)
        if args.grid:
            overrides.update(args.grid)
        if args.algorithm:
            overrides['algorithm'] = args.algorithm
        if args.foxglove is not None:
            overrides['foxglove_port'] = args.foxglove
        rate = None
        if args.rate is not None:
            try:
                rate = float(args.rate)
            except ValueError:
                rate = math.nan
            if not (math.isfinite(rate) and rate > 0):
                msg = f'--rate {args.rate}: must be a positive number (1 is the recorded speed)'
                raise HipMehlError(msg)
        if args.start_state is not None and args.resume is not None:
            msg = '--start-state and --resume: give one (a resume continues its own state)'
            raise HipMehlError(msg)
        interruptible()
        summary = replay(
            args.bag,
            out=args.out,
            overrides=overrides,
            progress=None if args.quiet else sys.stderr,
            resume=args.resume,
            start_state=args.start_state,
            rate=rate,
        )
        print(summary.text())
        return 0 if summary.solved else 1
    if args.command == 'node':
        return _node(args)
    if args.command == 'report':
        from hip_mehl_ros.report import report
        from hip_mehl_ros.sweep_report import is_sweep, sweep_report

        page = (sweep_report if is_sweep(args.results) else report)(args.results, args.out)
        print(f'wrote {page} and its figures')
        return 0
    if args.command == 'wear-rate':
        return _wear_rate(args)
    if args.command == 'periodic':
        return _periodic(args)
    if args.command == 'sweep':
        from hip_mehl_ros.sweep import load_spec, run_sweep

        if args.workers is not None and args.workers < 1:
            msg = f'--workers {args.workers}: need at least 1'
            raise HipMehlError(msg)
        spec = load_spec(args.spec)
        rows = run_sweep(
            spec,
            scheduler=args.scheduler,
            workers=args.workers,
            progress=None if args.quiet else sys.stderr,
        )
        failed = [r for r in rows if r['status'] != 'ok']
        print(
            f'{len(rows) - len(failed)} of {len(rows)} cases done, {len(failed)} failed: '
            f'{spec.out / "results.parquet"}'
        )
        return 0
    if args.command == 'study':
        from hip_mehl_ros.report import clearance_figures
        from solver.clearance import CLEARANCES, run_case, table

        if args.grid < 5 or args.grid % 2 == 0 or args.steps < 1:
            msg = f'--grid {args.grid} --steps {args.steps}: need an odd grid >= 5 and >= 1 step'
            raise HipMehlError(msg)
        cases = [run_case(c, args.grid, args.steps) for c in CLEARANCES]
        print(table(cases))
        for path in clearance_figures(cases, args.out):
            print(f'wrote {path}')
        return 0
    if args.command == 'bag':
        from hip_mehl_ros import bags

        if args.bag_command == 'info':
            data = bags.info(args.bag)
            print(json.dumps(data, indent=1) if args.json else bags.format_info(data))
        elif args.bag_command == 'export':
            data = bags.export(args.bag, args.out, fields=args.fields)
            print(f'wrote {args.out}: {len(data["t"])} steps, arrays {", ".join(sorted(data))}')
        elif args.bag_command == 'repair':
            out, count = bags.repair(args.bag, args.out)
            print(f'recovered {count} messages into {out}')
        else:
            for t, m in bags.echo(args.bag, args.topic, args.limit, arrays=not args.no_arr):
                print(f'--- {t / 1e9:.9f}\n{bags.dumps(m)}')
        return 0
    return _bridge(args)


def _wear_rate(args: argparse.Namespace) -> int:
    from hip_mehl_ros.node import DEFAULT_SETTING
    from hip_mehl_ros.wear_rate import coarser, run_in_figure, wear_rate
    from solver import Parameters
    from solver.activity import load_profile
    from solver.gait.cycle import BODY_WEIGHT_SUBJECT01

    extra = _params(args.param, solver_only=True)
    setting = {**DEFAULT_SETTING, **extra, **(args.grid or {})}
    if args.substeps is not None:
        setting['substeps'] = args.substeps
    P = Parameters(**setting)
    profile = load_profile(args.profile)
    interruptible()
    result = wear_rate(
        args.bag,
        profile,
        P,
        cycles=args.cycles,
        cycles_per_year=args.cycles_per_year,
        body_weight=args.body_weight or BODY_WEIGHT_SUBJECT01,
        check=None if args.no_check else coarser(P),
        cache=args.cache,
        progress=None if args.quiet else sys.stderr,
    )
    out = args.out or Path('results') / 'wear-rate' / f'{args.bag.name}-run-in.png'
    run_in_figure(result.table, out, args.bag.name, args.cycles_per_year)
    if args.json:
        print(json.dumps({**result.to_json(), 'figure': str(out)}, indent=1))
    else:
        print(result.text())
        print(f'figure:             {out}')
    return 0


def _periodic(args: argparse.Namespace) -> int:
    from hip_mehl_ros.node import DEFAULT_SETTING
    from hip_mehl_ros.periodic import find_periodic, save_state
    from solver import Parameters

    setting = {**DEFAULT_SETTING, **_params(args.param, solver_only=True), **(args.grid or {})}
    P = Parameters(**setting)
    interruptible()
    report = find_periodic(
        args.bag,
        P,
        tol=args.tol,
        max_cycles=args.max_cycles,
        progress=None if args.quiet else sys.stderr,
    )
    if args.save_state is not None:
        save_state(args.save_state, report)
    if args.json:
        out = report.to_json()
        if args.save_state is not None:
            out['state_file'] = str(args.save_state)
        print(json.dumps(out, indent=1))
    else:
        print(report.text())
        if args.save_state is not None:
            print(f'state:              {args.save_state}')
    if not report.found.converged:
        print(
            f'hip-mehl periodic: did not settle within --max-cycles {args.max_cycles} '
            f'(last residual {report.found.residual:.3g})',
            file=sys.stderr,
        )
        return 1
    return 0


def _make_bag(args: argparse.Namespace) -> int:
    from hip_mehl_ros.bags import write_input_bag
    from solver.gait import make_cycle

    options = None
    if args.source == 'csv':
        columns = dict(item.split('=', 1) for item in args.columns.split(',') if item)
        options = {
            'columns': columns,
            'load_unit': args.load_unit,
            'body_weight': args.body_weight,
            'angle_unit': args.angle_unit,
            'time_unit': args.time_unit,
            'axes': args.axes,
        }
    cycle = make_cycle(
        args.source,
        samples_per_cycle=args.rate,
        cycles=args.cycles,
        period=args.period,
        side=args.side,
        load=args.load,
        csv_path=args.csv,
        csv_options=options,
    )
    out = (
        args.out
        or Path('bags') / f'{args.source}-{args.cycles}cycle{"s" if args.cycles > 1 else ""}'
    )
    write_input_bag(cycle, out)
    skipped = int(cycle.extra.get('skipped_lines', '0'))
    print(
        f'wrote {out}: {cycle.time.size} samples, {args.cycles} cycle(s) of {cycle.period:.4f} s'
        + (f', {skipped} malformed line(s) skipped' if skipped else '')
    )
    return 0


def _node(args: argparse.Namespace) -> int:
    from rclpy.parameter import Parameter

    from hip_mehl_ros.checkpoint import keep_initial_state
    from hip_mehl_ros.node import MehlNode
    from hip_mehl_ros.recorder_process import RecorderProcess
    from hip_mehl_ros.session import live_executor

    # the live node: the solver in a process of its own unless asked otherwise
    params = {'solver_process': True, **_params(args.param)}
    if args.grid:
        params.update(args.grid)
    if args.checkpoint is not None:
        params['checkpoint'] = str(args.checkpoint)
    if args.foxglove is not None:
        params['foxglove_port'] = args.foxglove
    if args.start_state is not None and not args.start_state.is_file():
        msg = f'--start-state {args.start_state}: no such file'
        raise HipMehlError(msg)
    interruptible()
    with tempfile.TemporaryDirectory() as scratch, ros_session() as (context, nodes):
        if args.start_state is not None:
            if args.checkpoint is None:  # a copy: the node writes its checkpoint on stop
                params['checkpoint'] = shutil.copy(args.start_state, scratch)
            elif not args.checkpoint.exists():  # a checkpoint of its own wins once written
                shutil.copy(args.start_state, args.checkpoint)
        overrides = [Parameter(k, value=v) for k, v in params.items()]
        node = MehlNode(
            context=context, parameter_overrides=overrides, hold=args.record is not None
        )
        nodes.append(node)
        executor = live_executor(context)
        executor.add_node(node)
        if args.record:
            config = json.dumps(node.config(), sort_keys=True)
            depth = int(node.get_parameter('qos_depth').value)
            recorder = RecorderProcess(args.record, depth, {'hip_mehl.config': config})
            nodes.insert(0, recorder)  # closed after the node's last answers (see below)
            if node.resumed is not None:
                keep_initial_state(args.record, node.resumed, recorder)
            node.wait_for_subscribers(executor, RECORDER_TIMEOUT)
        print(
            'hip-mehl node: waiting for /hip/wrench and /hip/twist (Ctrl-C to stop)',
            file=sys.stderr,
        )
        spin_until_interrupted(executor)
        node.close()  # the step in progress ends; its answers reach the recorder:
        spin_for(executor, DRAIN_S)
        print(f'hip-mehl node: {node.steps} steps, {node.failures} failed', file=sys.stderr)
    return 0


def _bridge(args: argparse.Namespace) -> int:
    from hip_mehl_ros.bridge import run_bridge

    with ros_session() as (context, _):
        epoch = round(args.epoch * 1e9)
        if args.file:
            try:
                stream = args.file.open()
            except OSError as exc:
                msg = f'{args.file}: cannot read ({exc.strerror})'
                raise HipMehlError(msg) from None
            with stream:
                report = run_bridge(
                    stream,
                    source=str(args.file),
                    context=context,
                    realtime=True,
                    speed=args.speed,
                    epoch_ns=epoch,
                    subscribers=args.subscribers,
                )
        else:
            report = run_bridge(
                sys.stdin,
                source='<stdin>',
                context=context,
                epoch_ns=epoch,
                subscribers=args.subscribers,
            )
    print(
        f'hip-mehl bridge: published {report.published} samples, '
        f'skipped {len(report.skipped)} malformed line(s)',
        file=sys.stderr,
    )
    return 0
