"""Reproduction items: validation, relative difference, JSON form."""

from __future__ import annotations

import math

import pytest

from suspension_gym.envs.reproduce.items import ITEM_KEYS, Item, check_unique, percent_change
from suspension_gym.envs.reproduce.report import parse_only


def test_rel_diff_and_json():
    it = Item("seed003.f_u.m2_17.6", "003, eq 29", "f_u", "Hz", 10.8, 10.79905177, "note")
    assert it.rel_diff == pytest.approx((10.79905177 - 10.8) / 10.8)
    js = it.to_json()
    assert tuple(js) == ITEM_KEYS
    assert js["ours"] == 10.7991  # 6 significant digits
    negative = Item("seed003.alpha_opt.aw_change", "003", "change", "%", -15.78, -15.5)
    assert negative.rel_diff == pytest.approx((-15.5 + 15.78) / 15.78)  # divides by |paper|


def test_no_paper_value_gives_no_rel_diff():
    it = Item("seed000.rms_body.triangular.motor", "000, Fig. 17", "rms", "m/s^2", None, 2.0)
    assert it.rel_diff is None and it.to_json()["rel_diff"] is None


BAD_IDS = ["seed3.x", "seed003", "seed003.F_u", "seed003..x", "seed005.x", "seed003.x y"]


@pytest.mark.parametrize("bad", BAD_IDS)
def test_bad_ids_rejected(bad):
    with pytest.raises(ValueError, match="id"):
        Item(bad, "p", "q", "-", 1.0, 1.0)


def test_non_finite_values_rejected():
    with pytest.raises(ValueError, match="finite"):
        Item("seed003.x", "p", "q", "-", 1.0, math.nan)
    with pytest.raises(ValueError, match="finite"):
        Item("seed003.x", "p", "q", "-", math.inf, 1.0)


def test_duplicates_and_helpers():
    a = Item("seed002.x", "p", "q", "-", None, 1.0)
    with pytest.raises(ValueError, match="duplicate"):
        check_unique([a, a])
    assert percent_change(1.243, 1.0) == pytest.approx(24.3)
    assert parse_only("seed001, seed003") == ("seed003", "seed001")  # report order
    assert parse_only(None) == ("seed003", "seed001", "seed002", "seed000")
    with pytest.raises(ValueError, match="seed007"):
        parse_only("seed007")
