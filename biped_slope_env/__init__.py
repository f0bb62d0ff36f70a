"""biped-slope-env: the paper's biped walking controller over unknown slopes, in MuJoCo."""
