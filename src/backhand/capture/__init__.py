"""Motion capture in: C3D markers -> the thesis's marker model (Appendix 2) -> the chain's joint
angles, and out to OpenSim (docs/motion-capture.md).

* :mod:`~backhand.capture.c3d`: :func:`read_c3d`, :func:`write_c3d` (ezc3d);
* :mod:`~backhand.capture.marker_model`: joint centres, segment frames, :func:`chain_inputs`;
* :mod:`~backhand.capture.racket`: racket frame, orientation in the hand, impact point;
* :mod:`~backhand.capture.impact`: impact instant and cropping;
* :mod:`~backhand.capture.pipeline`: :func:`from_c3d`, motion CSV and trial file;
* :mod:`~backhand.capture.opensim`: ``.mot`` and ``.trc`` export.
"""

from backhand.capture.c3d import MarkerData, read_c3d, write_c3d
from backhand.capture.marker_model import SubjectMarkers, arm_model, chain_inputs, load_subject
from backhand.capture.pipeline import Capture, from_c3d, process, write_motion_csv, write_trial_file

__all__ = ["MarkerData", "read_c3d", "write_c3d", "SubjectMarkers", "arm_model", "chain_inputs", "load_subject",
           "Capture", "from_c3d", "process", "write_motion_csv", "write_trial_file"]
