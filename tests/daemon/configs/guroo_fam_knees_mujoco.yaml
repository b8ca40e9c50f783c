# guroo_fam_knees.yaml (FAM on the knees) with MuJoCo moving the GuRoo.
include: [guroo_fam_knees.yaml, ../../../config/hal/mujoco.yaml]
