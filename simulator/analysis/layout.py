"""The per-case ``steady.nc`` layout the aggregator reads: the one place it is defined.

The simulator writes, and :mod:`simulator.analysis.campaign` reads, one small netCDF file per
case, ``results/cases/<case>/steady.nc``, laid out as follows (names and units from DATA.md):

Global attributes (case parameters; numbers in the SI units listed in ``CASE_PARAMETERS``)
    ``case``                 case id (string); when absent the name of the file's folder is used
    ``group``                campaign group (string), e.g. ``"eta_f"`` or ``"gamma_dot+sigma_s"``
    ``eta_f``                fluid dynamic viscosity ηf                    [Pa s]
    ``gamma_dot_imposed``    imposed shear rate γ̇                          [s-1]
    ``sigma_s``              confining stress of the top wall σs           [Pa]
    ``density_ratio``        r = ρs/ρf                                     [1]
    ``rho_f``, ``rho_s``     fluid and grain densities                     [kg m-3]
    ``d_mean``               mean grain diameter d                         [m]
    ``Conventions``, ``simulator_version``, ``case_hash``   (carried, not checked)
    ``<kind>_<key>``         every setting of the case, kind one of ``SETTING_KINDS``
                             (e.g. ``resolution_gap_d``); carried into the campaign

    Attributes cannot carry units in CF, so their units are fixed by this table; a parameter
    written instead as a 0-d variable is also accepted, and then its ``units`` are checked.

Data variables (all 0-d, float, each with ``units`` and ``long_name`` attributes)
    for every statistical quantity ``q`` of ``QUANTITIES``: ``q`` (mean over the steady window),
    ``q_std`` (standard deviation of the fluctuations), ``q_sem`` (standard error of the mean,
    autocorrelation accounted for); ``_std`` and ``_sem`` carry the units of ``q``.
    ``REQUIRED`` quantities must be present (with ``_std`` and ``_sem``) in every file; the
    others may be absent (they become NaN for that case, listed in the campaign's
    ``missing_variables`` attribute). The run costs ``COSTS`` are plain 0-d variables.
    Any further 0-d variable is carried if it has a ``units`` attribute (DATA.md: add freely).

A variable whose ``units`` are missing, or differ from the table, is an error naming the file and
the variable (:class:`LayoutError`).
"""

from __future__ import annotations

#: name -> (units, long_name). Global attributes of steady.nc, coordinates of campaign.nc.
CASE_PARAMETERS: dict[str, tuple[str, str]] = {
    "eta_f": ("Pa s", "fluid dynamic viscosity"),
    "gamma_dot_imposed": ("s-1", "imposed shear rate"),
    "sigma_s": ("Pa", "confining stress applied by the top wall"),
    "density_ratio": ("1", "grain to fluid density ratio rho_s/rho_f"),
    "rho_f": ("kg m-3", "fluid density"),
    "rho_s": ("kg m-3", "grain density"),
    "d_mean": ("m", "mean grain diameter"),
}

#: The kinds of settings a case records as ``<kind>_<key>`` attributes (the blocks of a case file).
SETTING_KINDS = ("material", "resolution", "run", "setup")


def is_setting(attribute: str) -> bool:
    """Whether a steady.nc attribute is one of the case's settings."""
    return attribute.split("_", 1)[0] in SETTING_KINDS and "_" in attribute


#: The four control parameters of the campaign (the paper's Fig. 2 groups vary one or two).
CONTROL_PARAMETERS = ("eta_f", "gamma_dot_imposed", "sigma_s", "density_ratio")

#: name -> (units, long_name) of the steady-state statistics; each comes with _std and _sem.
QUANTITIES: dict[str, tuple[str, str]] = {
    "phi": ("1", "packing fraction in the control volume"),
    "mu": ("1", "bulk friction coefficient sigma_t/sigma_n from the granular stress"),
    "sigma_t": ("Pa", "granular shear stress"),
    "sigma_n": ("Pa", "granular normal stress sigma_s + sigma_L"),
    "gamma_dot": ("s-1", "shear rate from the grain velocity profile"),
    "profile_r2": ("1", "R2 of the linear fit of the grain velocity profile"),
    "I": ("1", "inertial number"),
    "Iv": ("1", "viscous number"),
    "St": ("1", "Stokes number"),
    "a_c": ("1", "fabric anisotropy"),
    "a_n": ("1", "normal force anisotropy"),
    "a_t": ("1", "tangential force anisotropy"),
    "Z": ("1", "coordination number"),
    "Z_no_rattlers": ("1", "coordination number without rattlers"),
    "sigma_fluid_xy": ("Pa", "fluid shear stress in the control volume"),
}

#: Quantities the fits need; a steady.nc without one of them (or its _std, _sem) is refused.
REQUIRED = ("phi", "mu", "sigma_n", "gamma_dot")

#: name -> (units, long_name) of 0-d per-case variables without statistics.
COSTS: dict[str, tuple[str, str]] = {
    "steady": ("1", "1 if a steady window was detected, else 0"),
    "homogeneous": ("1", "1 if the case passed the homogeneity check, else 0"),
    "wall_time": ("s", "run wall-clock time"),
    "lbm_steps": ("1", "lattice Boltzmann steps taken"),
    "dem_steps": ("1", "DEM steps taken"),
}

STAT_SUFFIXES = ("", "_std", "_sem")


def expected_units() -> dict[str, str]:
    """Every known variable name (with its _std, _sem) -> the units it must carry."""
    out = {name: units for name, (units, _) in CASE_PARAMETERS.items()}
    for name, (units, _) in QUANTITIES.items():
        for suffix in STAT_SUFFIXES:
            out[name + suffix] = units
    out.update({name: units for name, (units, _) in COSTS.items()})
    return out


def long_name(name: str) -> str:
    """long_name for a known variable, suffixed for its _std and _sem."""
    for suffix, what in (("_std", "standard deviation of "), ("_sem", "standard error of mean ")):
        if name.endswith(suffix) and name[: -len(suffix)] in QUANTITIES:
            return what + QUANTITIES[name[: -len(suffix)]][1]
    for table in (CASE_PARAMETERS, QUANTITIES, COSTS):
        if name in table:
            return table[name][1]
    return name


class LayoutError(ValueError):
    """A steady.nc (or failure record) does not follow the layout: names the file and variable."""
