"""docs/data.md, the output contract: it keeps the design notes' names (the files each scene
and the analysis write are checked against it where their tests make them)."""


def test_the_contract_keeps_the_design_notes_names_with_their_units(documented):
    for name, unit in {"eta_f": "Pa s", "gamma_dot_imposed": "s-1", "sigma_s": "Pa",
                       "density_ratio": "1", "rho_s": "kg m-3", "d_mean": "m", "phi": "1",
                       "mu": "1", "sigma_n": "Pa", "gamma_dot": "s-1", "phi_sem": "1",
                       "mu_std": "1", "a_t": "1", "Z_no_rattlers": "1", "sigma_fluid_xy": "Pa",
                       "homogeneous": "1", "wall_time": "s", "lbm_steps": "1",
                       "alpha_v_err": "1", "mu_c_paper": "1", "collapse_rms_Im_mu": "1"}.items():
        assert documented.get(name) == unit, name
