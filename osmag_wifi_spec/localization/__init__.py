"""Localization: pure numpy/scipy on arrays and map-model objects (walls, model, localizer)."""
