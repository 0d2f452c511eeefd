"""ros_utils.wall_profile: nested charges count once, to the innermost category; threads charge apart; unknown
categories are refused by name. The sleeps only make the charged spans distinct: every bound is an inequality that
holds however long the machine takes."""
import threading
import time

import pytest

from ros_utils import wall_profile as wp


def test_a_nested_charge_is_taken_out_of_the_enclosing_one():
    before = wp.totals()
    t0 = time.perf_counter()
    with wp.charged("vision"):
        time.sleep(0.01)
        with wp.charged("render"):
            time.sleep(0.02)
    elapsed_s = time.perf_counter() - t0
    spent = wp.spent_since(before)
    assert spent["render"] >= 0.02 and spent["vision"] >= 0.01
    assert spent["vision"] + spent["render"] <= elapsed_s          # never more than the time that passed
    assert spent["planning"] == spent["sim_step"] == 0.0


def test_the_same_category_nested_counts_once():
    before = wp.totals()
    t0 = time.perf_counter()
    with wp.charged("planning"):
        with wp.charged("planning"):
            time.sleep(0.01)
    elapsed_s = time.perf_counter() - t0
    assert 0.01 <= wp.spent_since(before)["planning"] <= elapsed_s


def test_threads_have_their_own_nesting_and_share_the_totals():
    before = wp.totals()
    inside = threading.Event()
    release = threading.Event()

    def sensor_thread():
        with wp.charged("render"):
            inside.set()
            release.wait(10.0)

    worker = threading.Thread(target=sensor_thread)
    with wp.charged("sim_step"):
        worker.start()
        inside.wait(10.0)
        time.sleep(0.01)
        release.set()
        worker.join()
    spent = wp.spent_since(before)
    # the thread's render is not nested in this thread's step: both count in full
    assert spent["render"] >= 0.01 and spent["sim_step"] >= 0.01


def test_a_decorated_function_is_charged_and_keeps_its_name():
    @wp.charging("vision")
    def estimate_pose(x):
        time.sleep(0.01)
        return 2 * x

    before = wp.totals()
    assert estimate_pose(3) == 6 and estimate_pose.__name__ == "estimate_pose"
    assert wp.spent_since(before)["vision"] >= 0.01


def test_an_exception_still_charges_and_propagates():
    before = wp.totals()
    with pytest.raises(KeyError):
        with wp.charged("planning"):
            time.sleep(0.01)
            raise KeyError("no plan")
    assert wp.spent_since(before)["planning"] >= 0.01
    with wp.charged("vision"):        # the stack was unwound: a later charge nests nowhere
        pass


@pytest.mark.parametrize("make", [lambda: wp.charged("physics").__enter__(), lambda: wp.charging("physics")])
def test_unknown_categories_are_refused_by_name(make):
    with pytest.raises(ValueError, match=r"unknown wall-time category 'physics'.*sim_step"):
        make()
