"""Start the LTV SIL graph natively: recorder, sensors, GNC, RCS and plant.

    ros2 launch ltv_bringup sil.launch.py scenario:=case1
    ros2 launch ltv_bringup sil.launch.py scenario:=/path/to/my.yaml run_dir:=/tmp/ltv/run1
    ros2 launch ltv_bringup sil.launch.py gnc:=external      # your own GNC (docs/interface.md)

The nodes get the parameters that ``ltv run`` passes them (``scenario``,
``seed``, ``disperse``, ``mode``, ``run_dir``, ``gnc``, ``use_sim_time``;
the plant also ``gnc_timeout_s`` and ``startup_timeout_s``).  The launch ends
when the plant exits (touchdown, crash, timeout or GNC watchdog).  Unlike
``ltv run`` it does not pick a free ROS_DOMAIN_ID, does not write
``summary.json`` and stops every node at once: set ROS_DOMAIN_ID (and, to stay
on this machine, ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST) yourself.
"""
import os
import time

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, LogInfo, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch_ros.actions import Node

# (ROS package, executable) of every node, in the start order of ``ltv run``;
# the plant starts last, once every other node can answer its first tick.
# tests/test_colcon.py checks these against the packages' console_scripts.
GRAPH_NODES = (
    ('ltv_nodes', 'recorder'),
    ('ltv_nodes', 'sensors'),
    ('ltv_nodes', 'rcs'),
    ('ltv_nodes', 'gnc'),
    ('ltv_nodes', 'plant'),
)

ARGUMENTS = (
    ('scenario', 'case1',
     'scenario YAML: a path, or the name of one installed with ltv_bringup (case1, case2, ...)'),
    ('seed', '0', 'random seed of the sensors, turbulence and dispersion'),
    ('disperse', 'false', 'draw the parameter dispersion from the seed'),
    ('mode', 'lockstep', 'lockstep (deterministic) or realtime'),
    ('gnc', 'builtin', 'builtin: start the gnc node; external: wait for a GNC on the contract topics'),
    ('run_dir', '', 'folder for run.mcap and node-*.json (default: ./runs/launch-<date>-<time>)'),
    ('gnc_timeout_s', '5.0', 'plant watchdog: failsafe after this long without a GNC command'),
    ('startup_timeout_s', '120.0', 'how long the plant waits for the graph to be ready'),
)


def _scenario_path(value: str) -> str:
    if os.path.isfile(value):
        return os.path.abspath(value)
    share = os.path.join(get_package_share_directory('ltv_bringup'), 'scenarios')
    for candidate in (os.path.join(share, value), os.path.join(share, value + '.yaml')):
        if os.path.isfile(candidate):
            return candidate
    raise RuntimeError(f"scenario '{value}': neither a file nor one of {sorted(os.listdir(share))}")


def _flag(value: str, name: str) -> bool:
    v = value.strip().lower()
    if v in ('true', '1', 'yes', 'on'):
        return True
    if v in ('false', '0', 'no', 'off'):
        return False
    raise RuntimeError(f'{name}:={value}: expected true or false')


def _setup(context, *args, **kwargs):
    arg = {name: context.launch_configurations[name] for name, _, _ in ARGUMENTS}
    mode = arg['mode']
    if mode not in ('lockstep', 'realtime'):
        raise RuntimeError(f"mode:={mode}: expected lockstep or realtime")
    gnc = arg['gnc']
    if gnc not in ('builtin', 'external'):
        raise RuntimeError(f"gnc:={gnc}: expected builtin or external")
    run_dir = arg['run_dir'] or os.path.join(os.getcwd(), 'runs', time.strftime('launch-%Y%m%d-%H%M%S'))
    run_dir = os.path.abspath(run_dir)
    os.makedirs(run_dir, exist_ok=True)
    params = {
        'scenario': _scenario_path(arg['scenario']),
        'seed': int(arg['seed']),
        'disperse': _flag(arg['disperse'], 'disperse'),
        'mode': mode,
        'run_dir': run_dir,
        'gnc': gnc,
        'use_sim_time': mode == 'lockstep',
    }
    plant_params = {
        'gnc_timeout_s': float(arg['gnc_timeout_s']),
        'startup_timeout_s': float(arg['startup_timeout_s']),
    }
    actions = [LogInfo(msg=f"LTV SIL: scenario {params['scenario']}, mode {mode}, gnc {gnc}, run folder {run_dir}")]
    for package, executable in GRAPH_NODES:
        if executable == 'gnc' and gnc == 'external':
            continue
        node = Node(
            package=package,
            executable=executable,
            output='screen',
            parameters=[dict(params, **plant_params) if executable == 'plant' else params],
        )
        actions.append(node)
        if executable == 'plant':
            # the flight is over when the plant exits: stop the rest of the graph
            actions.append(RegisterEventHandler(OnProcessExit(
                target_action=node,
                on_exit=[EmitEvent(event=Shutdown(reason='plant finished'))])))
    return actions


def generate_launch_description():
    return LaunchDescription(
        [DeclareLaunchArgument(name, default_value=default, description=text)
         for name, default, text in ARGUMENTS]
        + [OpaqueFunction(function=_setup)])
