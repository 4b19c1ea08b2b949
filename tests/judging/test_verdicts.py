"""Verdicts that depend on the campaign's length: u_settles does not judge a short campaign
against trial 1, whose u flies the initial estimates."""

from ailc.judging.verdicts import check_u_settles


def _rows(umax):
    return [
        {
            "trial": k + 1,
            "max_abs_u": u,
            "max_abs_z1": 0.1,
            "rms_z1": 0.05,
            "diverged": 0,
            "samples": 10,
            "reason": "",
        }
        for k, u in enumerate(umax)
    ]


def test_a_short_campaign_is_not_judged_against_trial_1():
    # 15 trials: trial 1's u is 12% smaller (no learned estimates yet), then flat: it settles
    f = check_u_settles(_rows([0.089] + [0.1] * 14))
    assert f.verdict == "yes" and f.numbers["u_window"] == 14 and f.numbers["u_window_start"] == 0.1


def test_growth_after_trial_1_is_still_caught():
    f = check_u_settles(_rows([0.089] + [0.1 * 1.05**k for k in range(14)]))
    assert f.verdict == "no"


def test_two_trials_compare_the_two():
    assert check_u_settles(_rows([0.1, 0.2])).verdict in ("no", "partly")


def test_twin_quality_words_follow_the_stated_rule():
    from ailc.judging.verdicts import twin_quality

    assert twin_quality(0.06).startswith("a good stand-in: its gamma is off by 6%")
    assert twin_quality(0.2).startswith("a rough stand-in")
    assert twin_quality(0.62).startswith("not a stand-in: its gamma is off by 62%")
    assert "unknown" in twin_quality(None)


def test_one_trial_tells_nothing_of_repetition_as_of_learning():
    from types import SimpleNamespace

    from ailc.judging.verdicts import check_learning, check_repetition

    facts = SimpleNamespace(disturbances=(("gust", ""),), varied=False)
    one = _rows([0.1])
    rep, learn = check_repetition(one, facts), check_learning(one)
    assert (rep.verdict, learn.verdict) == ("n/a", "n/a"), rep.text
    assert "partly" not in rep.text and "100%" not in rep.text
    one[0]["diverged"] = 1  # trial 1 diverged alone: still nothing to compare it with
    assert check_repetition(one, facts).verdict == "n/a"
    # two trials: judged again (trial 2 at 10% of trial 1's: learned; at 60%: partly)
    two = _rows([0.1, 0.1])
    two[1]["max_abs_z1"] = 0.01
    assert check_repetition(two, facts).verdict == "yes"
    two[1]["max_abs_z1"] = 0.06
    assert check_repetition(two, facts).verdict == "partly"
    two[1]["diverged"] = 1
    assert check_repetition(two, facts).verdict == "no"


def test_the_twin_is_called_alike_only_within_the_factor():
    from ailc.judging.verdicts import twin_band_words, twin_verdict

    far = {"same_verdict": ["a"], "different_verdict": []}
    f = twin_verdict(far | {"last_rms_z1_jsbsim_over_twin": 3.87, "last_max_abs_z1_jsbsim_over_twin": 2.39})
    assert f.verdict == "partly" and "alike)" not in f.text.replace("not alike)", "")
    assert "rms z1 beyond a factor 2, max|z1| beyond a factor 2: not alike" in f.text
    near = twin_verdict(far | {"last_rms_z1_jsbsim_over_twin": 1.2, "last_max_abs_z1_jsbsim_over_twin": 1.1})
    assert near.verdict == "yes" and "(within a factor 2: alike)" in near.text
    # one ratio out, either way (0.4 < 1/2), or unknown: not alike, naming it
    assert twin_band_words(1.2, 0.4) == "max|z1| beyond a factor 2: not alike"
    assert twin_band_words(2.0, 0.5) == "within a factor 2: alike"  # (the band's ends are inside)
    assert twin_band_words(None, 1.0) == "rms z1 unknown: not alike"
    assert twin_band_words(float("nan"), 2.01) == "rms z1 unknown, max|z1| beyond a factor 2: not alike"
