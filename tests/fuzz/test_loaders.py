"""Fuzzing the problem and catalogue loaders: every outcome is a model or one clear error.

See :mod:`tests.fuzz.properties` for what is checked and :mod:`tests.fuzz.strategies` for the
inputs. Each test runs one target of ``properties.TARGETS`` with the CI budget.
"""

from __future__ import annotations

from typing import Any

from hypothesis import given

from .conftest import fuzz_settings
from .properties import Workspace
from .targets import TARGETS

T = {t.name: t for t in TARGETS}


@fuzz_settings(1.0)
@given(example=T["problem_random_document"].strategy)
def test_problem_random_document(workspace: Workspace, example: Any) -> None:
    T["problem_random_document"].run(workspace, example)


@fuzz_settings(0.7)
@given(example=T["catalog_random_document"].strategy)
def test_catalog_random_document(workspace: Workspace, example: Any) -> None:
    T["catalog_random_document"].run(workspace, example)


@fuzz_settings(2.0)
@given(example=T["problem_mutation"].strategy)
def test_problem_mutation(workspace: Workspace, example: Any) -> None:
    T["problem_mutation"].run(workspace, example)


@fuzz_settings(1.0)
@given(example=T["problem_unit_strings"].strategy)
def test_problem_unit_strings(workspace: Workspace, example: Any) -> None:
    T["problem_unit_strings"].run(workspace, example)


@fuzz_settings(1.5)
@given(example=T["catalog_mutation"].strategy)
def test_catalog_mutation(workspace: Workspace, example: Any) -> None:
    T["catalog_mutation"].run(workspace, example)


@fuzz_settings(1.0)
@given(example=T["problem_bytes"].strategy)
def test_problem_bytes(workspace: Workspace, example: Any) -> None:
    T["problem_bytes"].run(workspace, example)


@fuzz_settings(1.5)
@given(example=T["problem_generated"].strategy)
def test_problem_generated(workspace: Workspace, example: Any) -> None:
    T["problem_generated"].run(workspace, example)


@fuzz_settings(0.7)
@given(example=T["analyze_mutation"].strategy)
def test_analyze_mutation(workspace: Workspace, example: Any) -> None:
    T["analyze_mutation"].run(workspace, example)


@fuzz_settings(1.0)
@given(example=T["hostile_paths"].strategy)
def test_hostile_paths(workspace: Workspace, example: Any) -> None:
    T["hostile_paths"].run(workspace, example)


@fuzz_settings(1.0)
@given(example=T["degenerate_model"].strategy)
def test_degenerate_model(workspace: Workspace, example: Any) -> None:
    T["degenerate_model"].run(workspace, example)


@fuzz_settings(0.3)
@given(example=T["resume_fault"].strategy)
def test_resume_fault(workspace: Workspace, example: Any) -> None:
    T["resume_fault"].run(workspace, example)
