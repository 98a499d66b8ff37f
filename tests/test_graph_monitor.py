"""The plant's graph integrity monitor (ltv_nodes.plant.PlantNode.monitor) on a simulated graph and
clock: every period it counts the endpoints; it reads the whole graph (nodes, GIDs) when a count
has changed since the last read, and at least every FULL_GRAPH_PERIOD_S: a foreign publisher
that adds an endpoint is found at the first period after it appears, one that replaced an endpoint
within a period (the counts unchanged) at the next full read.  (The real graph:
tests/test_integrity.py.)"""
from __future__ import annotations

import types

import pytest

from ltv_nodes import plant as plant_node
from ltv_nodes.plant import FULL_GRAPH_PERIOD_S, PlantNode

TOPIC = "/ltv/gnc/command"
OWN = {"gid-gnc": "/ltv_gnc"}


class Graph:
    """The ROS graph as the monitor queries it, with a count of the full reads."""

    def __init__(self):
        self.publishers = dict(OWN)
        self.full_reads = 0

    def counts(self):
        return (len(self.publishers), 1)

    def read(self):
        self.full_reads += 1
        return {TOPIC: {"publishers": dict(self.publishers), "subscribers": {"gid-rcs": "/ltv_rcs"}}}


@pytest.fixture
def world(monkeypatch):
    clock = types.SimpleNamespace(now=1000.0)
    monkeypatch.setattr(plant_node, "time", types.SimpleNamespace(monotonic=lambda: clock.now))
    graph = Graph()
    found = []
    node = types.SimpleNamespace(
        endpoints={TOPIC: {"publishers": dict(OWN), "subscribers": {"gid-rcs": "/ltv_rcs"}}},
        intrusion=None, monitor_period_s=0.05, _next_monitor=0.0, _counts_seen=None, _next_full_graph=0.0,
        monitor_s=0.0, full_graph_queries=0, extra_subscribers=[],
        endpoint_counts=graph.counts, graph=graph.read,
        found_foreign=lambda node_name, topic, gid: found.append((node_name, topic, gid)),
        get_logger=lambda: types.SimpleNamespace(warning=lambda _text: None))
    return types.SimpleNamespace(clock=clock, graph=graph, node=node, found=found)


def run_periods(world, n: int) -> None:
    for _ in range(n):
        PlantNode.monitor(world.node)
        world.clock.now += world.node.monitor_period_s


def test_unchanged_counts_read_the_whole_graph_only_once_per_full_period(world):
    periods = int(round(3 * FULL_GRAPH_PERIOD_S / world.node.monitor_period_s))
    run_periods(world, periods)
    assert world.graph.full_reads == 3  # the first period, then one per FULL_GRAPH_PERIOD_S
    assert world.node.full_graph_queries == 3 and world.found == []


def test_a_new_publisher_is_found_at_the_next_period(world):
    run_periods(world, 3)
    reads = world.graph.full_reads
    world.graph.publishers["gid-spoof"] = "/spoofer"
    run_periods(world, 1)
    assert world.graph.full_reads == reads + 1
    assert world.found == [("/spoofer", TOPIC, "gid-spoof")]


def test_a_publisher_replaced_with_the_counts_unchanged_is_found_within_a_full_period(world):
    run_periods(world, 1)
    del world.graph.publishers["gid-gnc"]
    world.graph.publishers["gid-spoof"] = "/spoofer"  # same count as before
    run_periods(world, 2)
    assert world.found == []  # not seen yet: the counts did not change
    run_periods(world, int(round(FULL_GRAPH_PERIOD_S / world.node.monitor_period_s)))
    assert world.found == [("/spoofer", TOPIC, "gid-spoof")]


def test_force_reads_the_whole_graph(world):
    run_periods(world, 1)
    reads = world.graph.full_reads
    PlantNode.monitor(world.node, force=True)
    assert world.graph.full_reads == reads + 1


def test_a_failed_graph_read_is_tried_again_at_the_next_period(world):
    run_periods(world, 1)
    world.graph.publishers["gid-spoof"] = "/spoofer"
    read = world.graph.read

    def failing():
        raise RuntimeError("graph not available")

    world.node.graph = failing
    run_periods(world, 1)
    assert world.found == []
    world.node.graph = read
    run_periods(world, 1)  # the counts still differ from those of the last successful read
    assert world.found == [("/spoofer", TOPIC, "gid-spoof")]


def test_counts_that_cannot_be_taken_mean_a_whole_read(world):
    run_periods(world, 1)
    reads = world.graph.full_reads

    def failing():
        raise RuntimeError("count failed")

    world.node.endpoint_counts = failing
    run_periods(world, 2)
    assert world.graph.full_reads == reads + 2
