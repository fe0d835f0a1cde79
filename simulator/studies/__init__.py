"""Studies: several variants of a scene run and tabulated (convergence, stability)."""
