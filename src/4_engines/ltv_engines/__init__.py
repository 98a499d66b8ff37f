"""Engines: the one tick of the blocks, the in-process loop, the batch (Monte Carlo) engine, the ROS 2 graph."""
