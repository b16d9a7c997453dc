"""The ball (Section 4): its flight between hits (Eqs. 11, 14, 16), the impact law (Eqs. 12-13) and
the search for the next hit."""

from .flight import Ball, G, desired_interval, flight, flight_time, launch_speed
from .hits import next_hit
from .impact import impact

__all__ = ["Ball", "G", "flight", "flight_time", "launch_speed", "desired_interval", "impact", "next_hit"]
