"""Choices and default values that the library and the command line share.

Kept apart, and free of numpy, scipy and lxml, so that ``osmag-tool --help``
can show them without importing the modules that use them. Those modules
import the names from here and keep them under their old names.
"""

from __future__ import annotations

from enum import StrEnum


class ScanFormat(StrEnum):
    """Scan file formats ``import-fingerprints`` reads."""

    jsonl = "jsonl"
    wigle = "wigle"
    iw = "iw"


class Method(StrEnum):
    """How the APs are positioned."""

    wall_aware = "wall-aware"
    paper = "paper"
    plain = "plain"


class FitMethod(StrEnum):
    """The fits :func:`~osmag_wifi_spec.localization.fitting.fit_model` makes."""

    censored = "censored"
    robust = "robust"
    two_stage = "two-stage"
    #: Every AP placed in the same fit as the model (:mod:`~osmag_wifi_spec.localization.selfcal`).
    joint = "joint"


class EvalMethod(StrEnum):
    """Localization methods ``evaluate`` can compare."""

    ap = "ap"
    centroid = "centroid"
    knn = "knn"
    horus = "horus"


class KnnStyle(StrEnum):
    """Distances of the KNN baseline (:mod:`osmag_wifi_spec.localization.knn` describes each)."""

    union = "union"
    scan = "scan"
    shared = "shared"
    powed = "powed"
    paper = "paper"


#: Neighbours of the weighted-KNN baseline.
DEFAULT_K = 3
#: The KNN distance: the best on the simulated area-held-out splits and the real blocks, and within
#: the noise of ``scan`` under the real walks (docs/results.md).
DEFAULT_KNN_STYLE = KnnStyle.powed
#: Spatial blocks of ``evaluate --cv blocks`` without a number.
DEFAULT_BLOCKS = 6
#: Most scans a calibration uses (a larger test set is subsampled, seed 0).
MAX_SCANS = 400
#: The paper's log-distance model: RSSI at 1 m (dBm), path-loss exponent, loss per wall (dB).
PAPER_RSSI0_DBM = -28.79
PAPER_N = 2.54
PAPER_WALL_DB = 10.77
#: Survey join: time window (s), radius (m) and the fastest a surveyor walks (m/s).
DEFAULT_WINDOW_S, DEFAULT_RADIUS_M, DEFAULT_MAX_SPEED = 4.0, 1.0, 1.5

#: Walks and tracking: a new walk (track) starts after a gap between scans longer than this (s).
WALK_MAX_GAP_S = 60.0
#: Tracking: the receiver's default top speed (m/s), a brisk walk.
TRACK_MAX_SPEED = 2.0
#: Tracking with odometry: its declared error per metre travelled (m/m) and per step between scans (m, each axis).
ODOMETRY_DRIFT, ODOMETRY_NOISE_M = 0.05, 0.1

#: ``simulate``'s default radio world per band: RSSI at 1 m (dBm), path-loss exponent, loss per wall and
#: per floor (dB); and the spread of the loss from wall to wall, relative to the band's mean.
SIMULATED_BANDS = {"5G": (-36.0, 2.4, 6.0, 16.0), "2G4": (-31.0, 2.3, 4.5, 13.0)}
SIMULATED_WALL_SPREAD = 0.35
