# State of one MEHL time step: eccentricity, loads, peaks and the solver's convergence.

uint8 REGIME_FULL_FILM = 0   # no node in contact
uint8 REGIME_MIXED = 1       # contact and lubricated areas coexist

std_msgs/Header header                 # stamp of the input sample this answers; frame_id "cup"
geometry_msgs/Vector3 eccentricity     # dimensionless eccentricity n = e / c, cup frame
geometry_msgs/Vector3 load             # load integrated from p_t, eq. (26), N, cup frame
geometry_msgs/Vector3 load_reference   # load from the input sample, N, cup frame
geometry_msgs/Vector3 omega            # angular velocity of the head, rad/s, cup frame
float64 p_max                          # peak total pressure, Pa
float64 h_min                          # minimum film thickness, m
uint8 regime                           # REGIME_FULL_FILM or REGIME_MIXED
uint32 iterations                      # Newton updates of this step
uint32 linear_solves                   # solves with the Reynolds Jacobian
uint32 substeps                        # backward-Euler steps the sample was solved in
uint32 retries                         # solves again in more substeps after a failure
float64[] pressure_residuals           # relative p_t change per update
float64[] load_residuals               # relative load error per outer iteration
float64 dt                             # time step from the header stamps, s
float64 step_time                      # wall time of the solve, s
bool converged
string error                           # why the step failed; empty when converged
