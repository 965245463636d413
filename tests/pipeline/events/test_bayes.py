"""Eq. 2–4 against closed-form values computed by hand."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.events.bayes import (
    combine_evidence,
    posterior_competing,
    posterior_joint,
    posterior_single,
)


def test_eq2_joint_likelihood() -> None:
    joint = np.array([[0.2, 0.0], [0.5, 0.4], [0.1, 0.4]])  # (H=3, T=2)
    priors = [0.5, 0.3, 0.2]
    post = posterior_joint(joint, priors)
    # t=0: 0.10, 0.15, 0.02 → / 0.27 ; t=1: 0, 0.12, 0.08 → / 0.20
    np.testing.assert_allclose(post[:, 0], [0.10 / 0.27, 0.15 / 0.27, 0.02 / 0.27])
    np.testing.assert_allclose(post[:, 1], [0.0, 0.6, 0.4])


def test_eq3_conditionally_independent_evidence() -> None:
    # H1: P(E1)=0.9, P(E2)=0.2 ; H2: P(E1)=0.3, P(E2)=0.6 ; priors 0.4 / 0.6
    lik = np.array([[[0.9], [0.2]], [[0.3], [0.6]]])
    post = posterior_competing(lik, [0.4, 0.6])
    # numerators 0.072 and 0.108, denominator 0.18
    np.testing.assert_allclose(post[:, 0], [0.4, 0.6])


def test_eq3_missing_evidence_is_marginalised() -> None:
    lik = np.array([[[0.9, 0.9], [0.2, np.nan]], [[0.3, 0.3], [0.6, np.nan]]])
    post = posterior_competing(lik, [0.4, 0.6])
    np.testing.assert_allclose(post[0], [0.4, 0.36 / 0.54])
    np.testing.assert_allclose(combine_evidence(lik)[:, 1], [0.9, 0.3])


def test_eq4_default_negation_is_one_half() -> None:
    lik = np.full((3, 4), 0.99)
    lik[2, 1] = 0.01  # third piece of evidence false at t=1
    post = posterior_single(lik, prior=0.5)
    all_true = 0.99**3 * 0.5 / (0.99**3 * 0.5 + 0.5**3 * 0.5)
    one_false = 0.99**2 * 0.01 / (0.99**2 * 0.01 + 0.125)
    np.testing.assert_allclose(post, [all_true, one_false, all_true, all_true])
    assert all_true == pytest.approx(0.8858759, abs=1e-7)


def test_eq4_explicit_negation_and_prior() -> None:
    lik_h = np.array([[0.8], [0.5]])
    lik_n = np.array([[0.2], [0.25]])
    post = posterior_single(lik_h, lik_n, prior=0.25)
    num = 0.8 * 0.5 * 0.25
    den = num + 0.2 * 0.25 * 0.75
    assert post[0] == pytest.approx(num / den)


@pytest.mark.parametrize(("mode", "expected"), [("uniform", [0.5, 0.5]), ("prior", [0.3, 0.7])])
def test_zero_denominator_modes(mode: str, expected: list[float]) -> None:
    lik = np.array([[[0.0, 1.0]], [[0.0, 1.0]]])
    post = posterior_competing(lik, [0.3, 0.7], zero_denominator=mode)
    np.testing.assert_allclose(post[:, 0], expected)
    np.testing.assert_allclose(post[:, 1], [0.3, 0.7])


def test_zero_denominator_default_is_nan() -> None:
    post = posterior_competing(np.zeros((2, 1, 3)), [0.5, 0.5])
    assert np.isnan(post).all()
    assert np.isnan(posterior_single(np.zeros((1, 2)), np.zeros((1, 2)))).all()


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: posterior_competing(np.ones((2, 3)), [0.5, 0.5]), r"\(H, E, T\)"),
        (lambda: posterior_competing(np.ones((2, 1, 3)), [0.5, 0.6]), "sum to 1"),
        (lambda: posterior_competing(np.ones((2, 1, 3)), [1.0]), r"shape \(2,\)"),
        (lambda: posterior_single(np.ones((2, 3)), np.ones((2, 2))), "shape"),
        (lambda: posterior_single(np.ones((2, 3)), prior=1.5), "prior"),
        (lambda: posterior_competing(-np.ones((2, 1, 3)), [0.5, 0.5]), ">= 0"),
        (
            lambda: posterior_joint(np.zeros((2, 1)), [0.5, 0.5], zero_denominator="x"),
            "zero_denominator",
        ),
    ],
)
def test_input_validation(call, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        call()
