"""The comparison with the paper that does not depend on the definition of I: μ(Φ) and the scale
k on Im, on synthetic campaigns made from the paper's laws with a known k and a known placement.

A campaign whose Im_paper = k·Im is made by writing the paper's laws with b/k and a·k (then
μc + δμ/(1 + (b/k)/Im) is eq. (2) at k·Im, and Φc/(1 + a k Im) eq. (3) at k·Im) at αv' =
αv_paper kv²/k², kv² the factor the placement puts on Iv (``KV2``). Tolerances: the synthetic
noise (σμ = 0.004, σΦ = 0.0008 on 62 cases) is what the fits report as their errors; we ask
|fit − truth| below 4 reported σ (probability ~1e-4 for a correct fit) and below an absolute
bound, so that an inflated error cannot hide a biased fit.
"""

import numpy as np
import pytest

import _synthetic_cases as syn
from simulator import rheology
from simulator.analysis import campaign, definitions, fits, fitting, paper
from simulator.analysis.scatter import Floor

PAPER = {k: v[0] for k, v in paper.PAPER.items()}


#: placement -> kv², the factor on Iv when I_paper = k I: d enters I but not Iv = ηf γ̇/σn;
#: γ̇ enters I and Iv once each; σn enters I as σn^-½ and Iv as σn^-1 (eq. 1 and Sec. III)
KV2 = {"d": lambda k: 1.0, "gamma_dot": lambda k: k, "stress": lambda k: k**2}


def _campaign(tmp_path, k, placement, seed=5):
    # Im_paper² = k² I² + αv_paper kv² Iv = k² (I² + αv' Iv) with αv' = αv_paper kv²/k²
    alpha_v = PAPER["alpha_v"] * KV2[placement](k) / k**2
    consts = {"mu_c": PAPER["mu_c"], "delta_mu": PAPER["delta_mu"], "b": PAPER["b"] / k,
              "phi_c": PAPER["phi_c"], "a": PAPER["a"] * k}
    cases = campaign.aggregate(syn.write_campaign(tmp_path, seed=seed, alpha_v=alpha_v,
                                                  consts=consts))
    return fits.fit_campaign(cases, n_boot=0), cases


@pytest.fixture(scope="module")
def scaled_fits(tmp_path_factory):
    """(k, placement) -> (fits, campaign) of that synthetic campaign, each made once (~5 s)."""
    made = {}

    def get(k, placement):
        if (k, placement) not in made:
            made[k, placement] = _campaign(tmp_path_factory.mktemp("scaled"), k, placement)
        return made[k, placement]
    return get


def test_the_paper_mu_of_phi_is_eqs_2_and_3_with_im_eliminated():
    Im = np.geomspace(1e-3, 1.0, 30)
    phi = rheology.phi_of_Im(Im, PAPER["phi_c"], PAPER["a"])
    expected = rheology.mu_of_Im(Im, PAPER["mu_c"], PAPER["delta_mu"], PAPER["b"])
    np.testing.assert_allclose(definitions.mu_of_phi_paper(phi), expected, rtol=1e-12)
    # denser than the critical state: no flow, the quasistatic friction
    assert definitions.mu_of_phi_paper(PAPER["phi_c"] + 0.01) == PAPER["mu_c"]


@pytest.mark.parametrize("k,placement", [(0.5, "stress"), (0.6, "d"), (1.6, "gamma_dot")])
def test_a_known_scale_on_im_and_its_placement_are_recovered(scaled_fits, k, placement):
    f, _ = scaled_fits(k, placement)
    # k at the fitted αv: 4 reported σ, and within 3 % (the error on this design is ~0.5 %)
    assert abs(float(f["I_scale"]) - k) < 4 * float(f["I_scale_err"])
    assert abs(float(f["I_scale"]) / k - 1) < 0.03
    assert definitions.favoured_placement(f) == placement
    placed = f["I_scale_placement_k"].sel(placement=placement)
    assert abs(float(placed) / k - 1) < 0.03
    # at its k, the scatter about the paper's laws is the noise (the sem written) ...
    assert float(f["I_scale_rms_mu"]) < 1.3 * 0.004
    assert float(f["I_scale_rms_phi"]) < 1.3 * 0.0008
    # ... and at k = 1 far more: the raw comparison mistakes the scale for a model error
    assert float(f["paper_rms_mu"]) > 3 * float(f["I_scale_rms_mu"])


def test_mu_of_phi_does_not_see_the_scale_on_im(scaled_fits):
    for f, made in (scaled_fits(0.5, "stress"), scaled_fits(1.0, "stress")):
        # both lie on the paper's μ(Φ) up to the noise: σμ = 0.004 and σΦ = 0.0008 carried
        # through the slope dμ/dΦ of μ(Φ) at each case; 30 % above that for 62 cases
        phi = made["phi"].sel(case=f["case"].values).values
        slope = np.gradient(definitions.mu_of_phi_paper(phi + [[-1e-6], [1e-6]]), axis=0)[0] / 1e-6
        expected = np.sqrt(np.mean(0.004**2 + (slope * 0.0008) ** 2))
        assert float(f["mu_of_phi_rms_paper"]) < 1.3 * expected
        assert abs(float(f["mu_of_phi_mean_paper"])) < 4 * expected / np.sqrt(f.sizes["case"])


def test_a_friction_off_the_paper_at_the_same_phi_shows_in_mu_of_phi_not_in_k(tmp_path):
    # μc 0.03 above the paper's: a model difference no rescaling of I can make
    consts = {"mu_c": PAPER["mu_c"] + 0.03, "delta_mu": PAPER["delta_mu"], "b": PAPER["b"],
              "phi_c": PAPER["phi_c"], "a": PAPER["a"]}
    made = campaign.aggregate(syn.write_campaign(tmp_path, seed=7, alpha_v=PAPER["alpha_v"],
                                                 consts=consts))
    cases, _ = fitting.select_cases(made, Floor.none("synthetic: the sem is the noise"))
    out, failures = definitions.definition_variables(cases, PAPER["alpha_v"])
    assert not failures
    # the mean offset is 0.03 up to the noise's 0.0045/sqrt(62) and k's small pull on Φ's side
    assert abs(out["mu_of_phi_mean_paper"][1] - 0.03) < 0.005
    # the offset is left where k cannot reach it: rms about the paper's laws at k still ~0.03
    assert out["I_scale_rms_mu"][1] > 0.02


def test_constants_with_k_are_the_paper_s_where_only_the_scale_differs(scaled_fits):
    f, _ = scaled_fits(0.5, "stress")
    raw, with_k = paper.compare_with_paper(f), paper.compare_with_paper(definitions.scaled(f))
    raw, with_k = ({r["name"]: r for r in rows} for rows in (raw, with_k))
    for name in ("b", "a"):  # b/k and a·k raw: twice and half the paper's, outside ± 30 %
        assert not raw[name]["within_tolerance"]
        assert abs(with_k[name]["fitted"] - PAPER[name]) < 4 * with_k[name]["err"], name
        assert with_k[name]["within_tolerance"], name
    for name in ("mu_c", "delta_mu", "phi_c", "alpha_v"):  # the stress scale leaves these
        assert with_k[name]["fitted"] == raw[name]["fitted"], name


def test_alpha_v_with_k_follows_the_favoured_placement(scaled_fits):
    f, _ = scaled_fits(0.6, "d")
    k = float(f["I_scale"])
    assert float(definitions.scaled(f)["alpha_v"]) == pytest.approx(float(f["alpha_v"]) * k**2)
    # the αv fitted on this campaign's Im is the paper's over k² (4 σ, and 10 %)
    assert abs(float(f["alpha_v"]) - 2 / 0.36) < 4 * float(f["alpha_v_err"])
    assert abs(float(definitions.scaled(f)["alpha_v"]) / PAPER["alpha_v"] - 1) < 0.1
