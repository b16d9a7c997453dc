"""The ball (Section 4): its flight between hits (Eqs. 11, 14, 16) and the impact law (Eqs. 12-13)."""

from .flight import (
           Ball,
           G,
           apex,
           desired_interval,
           flight,
           flight_time,
           launch_speed,
)
from .hits import next_hit
from .impact import impact

__all__ = ["G", "Ball", "apex", "desired_interval", "flight", "flight_time", "launch_speed",
           "impact", "next_hit"]
