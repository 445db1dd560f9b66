"""Wheel tread wear of one stacker-crane wheel: the FMU ``wear`` (one instance per wheel).

The tread is unrolled into a grid of cells (``grid``); Archard's law with Jendel's wear map
(``archard``) gives the worn volume, distributed onto the grid either by the paper's parabolic
stamp (``paper``, Yu, Zhang and Fottner 2025, eq. (1)-(6)) or by local Archard integration over
the contact FMU's strips (``strip``), for every contact patch the contact FMU publishes
(``MAX_PATCHES`` patches, their strips in ``MAX_STRIPS`` slots).  Cell values belong to the
cell centres and are read at the profile points y_k by linear interpolation (``grid``).  After
a run the grid is amplified (``amplify``, paper eq. (7)) and turned into the next wheel profile
(``profile``).  ``model`` steps all of it like the FMU does and is the oracle of
``components/native/wear.c``; ``analysis`` evaluates the accumulated depth over iterations
(fit, stage wear rates, cycles to a wear limit, profile centroid); ``contact_stats`` sums up what
the contact did in the wearing steps (Archard volume per Jendel region, peak pressures and patch
sizes and the patch position weighted by the volume they wore, the share worn in multi-patch
steps, the time and the volume in gross slip).
"""

from __future__ import annotations

from components.crane_params import R0, TREAD_WIDTH
from components.variables import EVENT_TOLERANCE, MAX_PATCHES, MAX_STRIPS, TREAD_POINTS, Variable, array, table
from components.wear.amplify import N_AMP, NORMAL, SIGMA
from components.wear.archard import JendelMap
from components.wear.contact_stats import JENDEL_REGIONS
from components.wear.grid import CELL
from components.wear.profile import UPDATE_LIMIT

#: Constants the C kernel reads from cw_vars.h (``CW_CONST_<name>``; fmus.registry).
C_CONSTANTS = {"UPDATE_LIMIT": UPDATE_LIMIT, "EVENT_TOLERANCE": EVENT_TOLERANCE}
#: Outputs are functions of the accumulated grid only: no direct feedthrough from the inputs.
_STATE_ONLY: tuple[str, ...] = ()

VARIABLES = table(
    Variable("method", "parameter", type="Integer", start=0,
             description="wear distribution: 0 paper (eq. 1-6 parabolic stamp), 1 strip (local Archard over FASTSIM strips)"),
    Variable("hardness", "parameter", unit="Pa", start=JendelMap.hardness,
             description="hardness H of the softer material (R260 rail, 260 HB)"),
    Variable("k1", "parameter", start=JendelMap.k1, description="Jendel wear coefficient, region 1 (mild, low sliding velocity)"),
    Variable("k2", "parameter", start=JendelMap.k2, description="Jendel wear coefficient, region 2 (severe)"),
    Variable("k3", "parameter", start=JendelMap.k3, description="Jendel wear coefficient, region 3 (mild, high sliding velocity)"),
    Variable("k4", "parameter", start=JendelMap.k4, description="Jendel wear coefficient, region 4 (catastrophic, high pressure)"),
    Variable("vs_12", "parameter", unit="m/s", start=JendelMap.vs_12, description="sliding velocity bounding Jendel regions 1 and 2"),
    Variable("vs_23", "parameter", unit="m/s", start=JendelMap.vs_23, description="sliding velocity bounding Jendel regions 2 and 3"),
    Variable("p_ratio", "parameter", start=JendelMap.p_ratio,
             description="pressure over hardness from which Jendel region 4 applies"),
    Variable("cell", "parameter", unit="m", start=CELL, description="edge length of the tread grid cells"),
    Variable("R0", "parameter", unit="m", start=R0, description="nominal wheel radius (grid circumference 2 pi R0)"),
    Variable("tread_width", "parameter", unit="m", start=TREAD_WIDTH, description="width of the rimless tread"),
    Variable("amplification", "parameter", type="Integer", start=NORMAL,
             description="amplification of the run's wear: 0 none, 1 linear, 2 normal (paper eq. 7), 3 gaussian"),
    Variable("N_amp", "parameter", type="Integer", start=N_AMP, description="amplification factor N"),
    Variable("sigma", "parameter", unit="m", start=SIGMA,
             description="standard deviation of the lateral shift of the amplification (paper eq. 7)"),
    Variable("sigma_measured", "parameter", type="Boolean", start=False,
             description="amplify with the run's own yc_std (the measured sigma) instead of sigma"),
    Variable("seed", "parameter", type="Integer", start=0,
             description="seed of the lateral shifts of the normal amplification (splitmix64)"),
    Variable("smoothing", "parameter", unit="m", start=0.0,
             description="lateral smoothing window of the profile update (triangular, volume kept); 0 off"),
    Variable("wear_from", "parameter", unit="s", start=0.0,
             description="no wear is counted in steps ending at or before this time (a warm-up whose transients are not wear)"),
    Variable("volume_conserving", "parameter", type="Boolean", start=False,
             description="paper method: rescale each stamp to carry exactly the Archard volume"),
    array("wheel_dr", TREAD_POINTS, "parameter", unit="m", start=0.0,
          description="radius loss of the profile this run started from, at tread position y_k"),
    Variable("output_path", "parameter", type="String", start="",
             description="if set, the run's unamplified grid is written here as .npy at terminate"),
    Variable("s_roll", "input", unit="m", start=0.0, description="rolled distance of the wheel (signed)"),
    Variable("V", "input", unit="m/s", start=0.0, description="rolling speed of the wheel (not needed: s_roll gives the path)"),
    array("patch_N", MAX_PATCHES, "input", unit="N", start=0.0, description="normal load of contact patch i (0: no patch)"),
    array("patch_yc", MAX_PATCHES, "input", unit="m", start=0.0, description="tread position of the centre of contact patch i"),
    array("patch_a", MAX_PATCHES, "input", unit="m", start=0.0,
          description="semi-axis in rolling direction of the equivalent ellipse of contact patch i"),
    array("patch_b", MAX_PATCHES, "input", unit="m", start=0.0,
          description="lateral semi-axis of the equivalent ellipse of contact patch i"),
    array("patch_p0", MAX_PATCHES, "input", unit="Pa", start=0.0, description="peak pressure of contact patch i"),
    array("patch_v_slide", MAX_PATCHES, "input", unit="m/s", start=0.0,
          description="mean sliding velocity P_i / |F_i| of contact patch i"),
    array("strip_y", MAX_STRIPS, "input", unit="m", start=0.0,
          description="tread position of the strip centre (patch i in slots 16 i .. 16 i + 15; unused slots 0)"),
    array("strip_w", MAX_STRIPS, "input", unit="m", start=0.0, description="width of the strip on the tread"),
    array("strip_work", MAX_STRIPS, "input", unit="N/m", start=0.0,
          description="integral over the strip of p |s| dx (one passage)"),
    array("strip_p", MAX_STRIPS, "input", unit="Pa", start=0.0, description="largest pressure in the strip"),
    array("strip_vs", MAX_STRIPS, "input", unit="m/s", start=0.0,
          description="mean sliding velocity in the strip"),
    Variable("gross_slip", "input", type="Boolean", start=False,
             description="the contact is in gross slip (the contact FMU's output of that name)"),
    Variable("volume_archard", "output", unit="m3", depends_on=_STATE_ONLY,
             description="Archard volume of the run, V = k F_N s / H summed"),
    Variable("volume", "output", unit="m3", depends_on=_STATE_ONLY,
             description="volume the grid received (paper method: 80 % of volume_archard unless volume_conserving)"),
    Variable("volume_lost", "output", unit="m3", depends_on=_STATE_ONLY,
             description="amplified volume that left the tread laterally"),
    Variable("depth_max", "output", unit="m", depends_on=_STATE_ONLY,
             description="largest circumferential-mean wear depth of a grid column in the run"),
    Variable("depth_max_y", "output", unit="m", depends_on=_STATE_ONLY,
             description="tread position of the largest circumferential-mean depth (parabola vertex through the deepest column centre and its neighbours)"),
    Variable("depth_max_cell", "output", unit="m", depends_on=_STATE_ONLY,
             description="largest wear depth of one cell in the run"),
    array("depth_profile", TREAD_POINTS, "output", unit="m", depends_on=_STATE_ONLY,
          description="circumferential mean of the run's unamplified wear at y_k (interpolated between column centres)"),
    array("depth_profile_max", TREAD_POINTS, "output", unit="m", depends_on=_STATE_ONLY,
          description="circumferential maximum of the run's unamplified wear at y_k (interpolated between column centres)"),
    array("wheel_dr_new", TREAD_POINTS, "output", unit="m", depends_on=_STATE_ONLY,
          description="wheel_dr plus the run's amplified, smoothed circumferential-mean wear at y_k"),
    Variable("out_of_roundness", "output", unit="m", depends_on=_STATE_ONLY,
             description="largest circumferential max minus mean of the amplified wear"),
    Variable("update_exceeds_limit", "output", type="Boolean", depends_on=_STATE_ONLY,
             description=f"one profile update deepens the profile by more than {UPDATE_LIMIT * 1e3:g} mm (Braghin et al. 2006)"),
    # what the contact did in the steps that wore (contact_stats)
    array("volume_region", JENDEL_REGIONS, "output", unit="m3", depends_on=_STATE_ONLY,
          description="Archard volume of the run in Jendel region r + 1 (paper: by patch p0, v_slide; strip: by strip p, v_s); sums to volume_archard"),
    Variable("p0_max", "output", unit="Pa", depends_on=_STATE_ONLY,
             description="largest peak pressure of a loaded patch in the steps that wore"),
    Variable("p0_mean", "output", unit="Pa", depends_on=_STATE_ONLY,
             description="mean patch peak pressure weighted by the patches' Archard volume"),
    Variable("a_mean", "output", unit="m", depends_on=_STATE_ONLY,
             description="mean semi-axis in rolling direction of the patches weighted by their Archard volume"),
    Variable("b_mean", "output", unit="m", depends_on=_STATE_ONLY,
             description="mean lateral semi-axis of the patches weighted by their Archard volume"),
    Variable("multi_patch_share", "output", depends_on=_STATE_ONLY,
             description="share of the Archard volume worn in steps with two or more loaded patches"),
    Variable("yc_mean", "output", unit="m", depends_on=_STATE_ONLY,
             description="mean tread position of the patch centres yc weighted by the patches' Archard volume"),
    Variable("yc_std", "output", unit="m", depends_on=_STATE_ONLY,
             description="standard deviation of the patch centres yc weighted by the patches' Archard volume (the measured sigma of eq. 7)"),
    Variable("gross_slip_time", "output", unit="s", depends_on=_STATE_ONLY,
             description="time of the counted steps (after wear_from) that ended in gross slip"),
    Variable("volume_gross_slip", "output", unit="m3", depends_on=_STATE_ONLY,
             description="Archard volume worn in the steps that ended in gross slip"),
)
