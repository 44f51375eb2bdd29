"""Trajectory manager: keeps the generated trajectories, splices them in at the connection time, drives the servo references at 1 kHz; MCAP recorder and bag tool."""
