"""What ``osmag-tool evaluate`` is asked to do: which of its options go together.

The checks speak the command's language (its flags), so they live with the
command, not in the library.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from osmag_wifi_spec.defaults import EvalMethod
from osmag_wifi_spec.errors import OsmAgError


class PlanError(OsmAgError, ValueError):
    """An evaluation asked for inputs that do not go together; ``option`` names the one to change.

    ``option`` is the command's flag to change.
    """

    def __init__(self, message: str, option: str) -> None:
        super().__init__(message)
        self.option = option


@dataclass(frozen=True)
class EvaluationPlan:
    """What to evaluate: a method, which inputs are given, and the folds of a cross-validation.

    The constructor refuses a plan that cannot run (:class:`PlanError`).
    ``cv`` is ``None`` without cross-validation; ``folds`` is then ``None``,
    as it is for leave-one-out.
    """

    method: EvalMethod
    has_map: bool
    has_test: bool
    has_fingerprints: bool
    cv: str | None = None
    folds: int | None = field(init=False, default=None)

    def __post_init__(self) -> None:
        object.__setattr__(self, "folds", _folds(self.cv, self.method))
        method, knn = self.method, self.method is EvalMethod.knn
        if knn and not self.has_fingerprints:
            raise PlanError("--method knn needs --fingerprints DB.osm", "--fingerprints")
        if not knn and self.has_fingerprints:
            raise PlanError("only --method knn uses a fingerprint database", "--fingerprints")
        if not knn and not self.has_map:
            raise PlanError(f"--method {method.value} needs --map AP_MAP.osm", "--map")
        if self.cv is not None and self.has_test and knn:
            raise PlanError("knn: give --test or --cv, not both", "--cv")
        if self.cv is not None and not self.has_test and method is EvalMethod.ap:
            raise PlanError("--cv with --method ap needs --test TEST.osm to calibrate on", "--test")
        if self.cv is None and not self.has_test:
            raise PlanError("give --test TEST.osm" + (" (or --cv loo)" if knn else ""), "--test")

    @property
    def cv_name(self) -> str:
        """The cross-validation in words: leave-one-out or K-fold."""
        return "leave-one-out" if self.folds is None else f"{self.folds}-fold"

    def check_folds(self, n: int, what: str) -> None:
        """Refuse more folds than ``n`` items (``what``: fingerprints, test scans)."""
        if self.folds is not None and not 2 <= self.folds <= n:
            raise PlanError(f"{self.folds} folds for {n} {what}: give 2 to {n}", "--cv")


def _folds(cv: str | None, method: EvalMethod) -> int | None:
    """None for leave-one-out (or no cv), else the number of folds."""
    if cv is None:
        return None
    if method is EvalMethod.centroid:
        raise PlanError("--cv works with --method ap or knn (the centroid learns nothing)", "--cv")
    if cv.strip().lower() == "loo":
        return None
    try:
        return int(cv)
    except ValueError:
        raise PlanError(f"{cv!r}: give loo or a number of folds such as 5", "--cv") from None
