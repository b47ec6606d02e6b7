"""What ``osmag-tool evaluate`` is asked to do: which of its options go together.

The checks speak the command's language (its flags), so they live with the
command, not in the library.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from osmag_wifi_spec.defaults import DEFAULT_BLOCKS, EvalMethod
from osmag_wifi_spec.errors import OsmAgError

if TYPE_CHECKING:
    from osmag_wifi_spec.localization.splits import Split

#: Methods that match scans against a fingerprint database.
FINGERPRINT_METHODS = (EvalMethod.knn, EvalMethod.horus)


class PlanError(OsmAgError, ValueError):
    """An evaluation asked for inputs that do not go together; ``option`` names the one to change.

    ``option`` is the command's flag to change.
    """

    def __init__(self, message: str, option: str) -> None:
        super().__init__(message)
        self.option = option


@dataclass(frozen=True)
class EvaluationPlan:
    """What to evaluate: a method, which inputs are given, and the split of a cross-validation.

    The constructor refuses a plan that cannot run (:class:`PlanError`).
    ``cv`` is ``None`` without cross-validation; ``split`` is then ``None``.
    """

    method: EvalMethod
    has_map: bool
    has_test: bool
    has_fingerprints: bool
    cv: str | None = None
    has_knn_style: bool = False
    split: Split | None = field(init=False, default=None)

    def __post_init__(self) -> None:
        object.__setattr__(self, "split", _split(self.cv, self.method))
        method, knn = self.method, self.method in FINGERPRINT_METHODS
        if knn and not self.has_fingerprints:
            raise PlanError(f"--method {method.value} needs --fingerprints DB.osm", "--fingerprints")
        if not knn and self.has_fingerprints:
            raise PlanError("only --method knn and horus use a fingerprint database", "--fingerprints")
        if self.has_knn_style and method is not EvalMethod.knn:
            raise PlanError("--knn-style goes with --method knn", "--knn-style")
        if not knn and not self.has_map:
            raise PlanError(f"--method {method.value} needs --map AP_MAP.osm", "--map")
        if self.cv is not None and self.has_test and knn:
            raise PlanError(f"{method.value}: give --test or --cv, not both", "--cv")
        if self.cv is not None and not self.has_test and method is EvalMethod.ap:
            raise PlanError("--cv with --method ap needs --test TEST.osm to calibrate on", "--test")
        if self.cv is None and not self.has_test:
            raise PlanError("give --test TEST.osm" + (" (or --cv loo)" if knn else ""), "--test")

    @property
    def cv_name(self) -> str:
        """The cross-validation in words: leave-one-out, K-fold, leave-one-walk-out, K spatial blocks."""
        return "" if self.split is None else self.split.name

    def check_folds(self, n: int, what: str) -> None:
        """Refuse more folds than ``n`` items (``what``: fingerprints, test scans)."""
        k = None if self.split is None else self.split.k
        if k is not None and k > n:
            raise PlanError(f"{k} folds for {n} {what}: give 2 to {n}", "--cv")


def _split(cv: str | None, method: EvalMethod) -> Split | None:
    """The split ``--cv`` names: loo, a number K, walks, blocks or blocks:K."""
    from osmag_wifi_spec.localization.splits import Split

    if cv is None:
        return None
    if method is EvalMethod.centroid:
        raise PlanError("--cv works with --method ap, knn or horus (the centroid learns nothing)", "--cv")
    word = cv.strip().lower()
    if word in ("loo", "walks"):
        return Split(word)  # type: ignore[arg-type]
    kind, number = ("blocks", word.removeprefix("blocks").lstrip(":=")) if word.startswith("blocks") \
        else ("random", word)
    if kind == "blocks" and not number:
        return Split("blocks", DEFAULT_BLOCKS)
    try:
        k = int(number)
    except ValueError:
        raise PlanError(f"{cv!r}: give loo or a number of folds such as 5, walks, or blocks:K", "--cv") from None
    if k < 2:
        raise PlanError(f"{cv!r}: {k} folds; give 2 to the number of scans", "--cv")
    return Split(kind, k)  # type: ignore[arg-type]
