"""The node graph's commands: ``run`` (the graph, through the orchestrator), ``node`` (one
built-in node of a run spread over hosts), ``check-node`` (a node against the topic contract)
and ``report`` (the results from a run's bag). They enter ``laser_station.ros`` only inside
their functions: rclpy is imported by the command that needs it."""

from __future__ import annotations

import math
from pathlib import Path
import sys

from laser_station.commands import common
from laser_station.scenario import ScenarioError, cut_text, load_scenario


def run(args) -> int:
    """``laser-station run``: the node graph through the orchestrator; its exit status."""
    from laser_station.app import output
    from laser_station.physics.constants import SECONDS_PER_DAY_s
    from laser_station.progress import PerigeeProgress
    from laser_station.ros import orchestrator
    from laser_station.ros.roles import BUILTIN_ROLES, STATION_ROLES

    scenario = load_scenario(args.scenario, args.overrides)
    common.check_record(args.record)
    if args.record is not None and args.no_record:
        raise ScenarioError(f"--record {args.record} with --no-record; expected one of them")
    replace, extra = common.replace_commands(args.replace), []
    if not 0.0 < args.connect_timeout <= SECONDS_PER_DAY_s:
        raise ScenarioError(f"--connect-timeout {args.connect_timeout:g}; expected "
                            f"0 < SECONDS <= {SECONDS_PER_DAY_s:g}")

    def is_force_role(role):  # neither built in nor a station's tracker or laser
        return (role not in BUILTIN_ROLES
                and role.rpartition("/")[2] not in STATION_ROLES)

    for role in [*replace, *args.external]:
        if is_force_role(role):
            extra.append(f"{role}/force")
    common.check_roles(scenario, list(replace) + list(args.external))
    common.check_domain_id(args.domain_id)
    common.check_out_dir(args.out or Path("runs"), "--out" if args.out else "the output folder")
    out_dir = args.out or output.new_run_dir("runs", "run")
    try:
        orchestrator.check_out_dir(out_dir)
    except orchestrator.RunError as exc:
        raise ScenarioError(str(exc)) from None
    try:
        with PerigeeProgress(scenario, enabled=not args.quiet) as bar:
            res = orchestrator.run(orchestrator.RunPlan(
                scenario, out_dir, domain_id=args.domain_id, record=not args.no_record,
                storage=args.storage, replace=replace, external=args.external,
                extra_force_topics=extra, record_mode=args.record, composed=args.composed,
                viz=not args.no_viz, connect_timeout_s=args.connect_timeout,
                progress=lambda t, hp_km, n: bar.update(t, hp_km * 1e3, n),
                finished=lambda result: bar.finish(result, result.interrupted),
                phase=bar.phase,
                announce=None if args.quiet else lambda d: bar.note(
                    f"laser-station: run on ROS_DOMAIN_ID={d}, folder "
                    f"{out_dir} (README: 'Listen to a running graph')")))
    except orchestrator.DomainTakenError as exc:  # refused before anything started
        if args.out is None:  # the folder made for it holds nothing, nor may its parent
            common.remove_empty_tree(Path(out_dir))
            common.remove_empty_tree(Path(out_dir).parent)
        common.error(exc)
        return common.EXIT_USAGE
    except orchestrator.RunError as exc:  # no free id, a lock folder not ours
        common.error(exc)
        return common.EXIT_FAILED
    if res.result is not None and not args.quiet:
        names = ("summary.json", "timeseries.csv", "altitude.png", "elevation.png",
                 "engagements.png", "groundtrack.png", "stations.png", "campaign.png", "beam.png",
                 "bag")
        common.print_result(res.result,
                            [res.out_dir / n for n in names if (res.out_dir / n).exists()])
    elif res.result is not None:
        common.warn_figures(res.result)
    if res.error:  # the last line printed: what went wrong, not a summary that looks fine
        sys.stdout.flush()
        common.error(res.error)
    return res.exit_code


def node(args) -> int:
    """``laser-station node``: this process becomes the node (``os.execve``)."""
    import os

    from laser_station.app import output
    from laser_station.ros import roles as ros_roles
    from laser_station.ros.nodes.base import END_WITH_RUN_VAR
    from laser_station.ros.params_file import write_params_file
    from laser_station.ros.processes import node_env

    scenario = load_scenario(args.scenario, args.overrides)
    common.check_record(args.record)
    roles = ros_roles.graph_roles(scenario, record=True)
    if args.role not in roles:
        raise ScenarioError(f"role {args.role!r}; expected one of {', '.join(roles)}")
    domain_id = args.domain_id
    common.check_domain_id(domain_id)
    env_id = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if domain_id is None and env_id:
        if not env_id.isdigit():
            raise ScenarioError(f"ROS_DOMAIN_ID {cut_text(env_id, 40)!r}; expected an integer "
                                f"0 <= N <= {common.MAX_DOMAIN_ID}")
        domain_id = int(env_id)
        common.check_domain_id(domain_id, "ROS_DOMAIN_ID")
    if domain_id is None:
        raise ScenarioError("laser-station node needs the run's domain id: --domain-id N "
                            "(or ROS_DOMAIN_ID)")
    label = args.role.replace("/", ".")
    common.check_out_dir(args.out or Path("runs"), "--out" if args.out else "the output folder")
    out_dir = (args.out or output.new_run_dir("runs", f"node-{label}")).resolve()
    (out_dir / "logs").mkdir(parents=True, exist_ok=True)
    params_file = out_dir / "params.yaml"
    write_params_file(params_file, scenario, ros_roles.params_for(
        scenario, out_dir, not args.no_record, args.storage, list(args.force_topic),
        args.record))
    env = node_env(domain_id, out_dir / "logs" / "ros", localhost=False)
    env["LASER_STATION_PARAMS"] = str(params_file)
    env[END_WITH_RUN_VAR] = "1"  # exit 0 once the run's propagator has left the graph
    cmd = ros_roles.builtin_command(args.role, params_file)
    print(f"laser-station node {args.role}: ROS_DOMAIN_ID={domain_id}, parameters "
          f"{params_file}", file=sys.stderr, flush=True)
    os.execve(cmd[0], cmd, env)  # the node itself gets the signals; its status is ours


def check_node(args) -> int:
    """``laser-station check-node``: 0 if the node conforms to the contract, 1 if not."""
    from laser_station.ros import checknode

    scenario = load_scenario(args.scenario, args.overrides)
    common.check_domain_id(args.domain_id)
    if not (math.isfinite(args.timeout) and 0.0 < args.timeout <= 3600.0):
        raise ScenarioError(f"--timeout {args.timeout!r}; expected 0 < SECONDS <= 3600")
    return checknode.main(args.role, args.node_command, scenario, args.domain_id, args.timeout)


def report(args) -> int:
    """``laser-station report``: the results of a recorded bag; the exit status."""
    from laser_station.ros import bag
    common.check_out_dir(args.out)
    try:
        result = bag.result_from_bag(args.bag)
    except bag.BagError as exc:
        common.error(exc)
        return common.EXIT_FAILED
    out_dir = args.out or args.bag.parent
    common.check_out_dir(out_dir, "--out" if args.out else "the bag's folder")
    paths = common.write_results(result, out_dir)
    if paths is None:
        return common.EXIT_FAILED
    if args.quiet:
        common.warn_figures(result)
    else:
        common.print_result(result, paths.values())
    return common.EXIT_OK

