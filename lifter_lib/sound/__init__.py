"""The sound (Section 2.1, Fig. 2): reading recordings, finding the impacts, and e from the intervals.

:mod:`.loading` reads files, bytes and arrays; :mod:`.detection` finds the impact onsets;
:mod:`.restitution` gives e and the heights from the intervals; :mod:`.phyphox` reads a phone's
event times; :mod:`.analysis` is the whole pipeline (:func:`analyze`); :mod:`.calibration` says
what the detector's confidence means; :mod:`.synth` renders the synthesized recordings.
"""

from .analysis import analyze, detect_impacts, match_impacts
from .calibration import calibrate
from .detection import DetectorSettings
from .loading import load_recording
from .restitution import compare_drift, restitution

__all__ = ["DetectorSettings", "analyze", "calibrate", "compare_drift", "detect_impacts", "load_recording",
           "match_impacts", "restitution"]
