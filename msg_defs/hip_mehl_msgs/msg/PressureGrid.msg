# Fields of one MEHL time step on the cup's spherical grid, eq. (16) of the paper:
# r_hat = (sin(theta) cos(phi), sin(theta) sin(phi), cos(theta)), cup frame, y = cup axis.
# Node (i, j) sits at (theta[i], phi[j]); the grid may be graded (unevenly spaced). Bags of
# versions without the theta/phi arrays (empty here) have evenly spaced nodes:
# theta_i = theta_min + i (theta_max - theta_min) / (n_theta - 1), phi_j likewise.
# The grid edges are the cup rim. Arrays are row-major: index i * n_phi + j.

std_msgs/Header header       # stamp of the input sample this answers; frame_id "cup"
uint32 n_theta               # nodes in theta, rim included
uint32 n_phi                 # nodes in phi, rim included
float64 theta_min            # rad
float64 theta_max            # rad
float64 phi_min              # rad
float64 phi_max              # rad
float64 cup_radius           # R = r + c, m
float64[] theta              # node angles theta_i, rad (n_theta)
float64[] phi                # node angles phi_j, rad (n_phi)
float64[] pressure           # fluid pressure p, Pa
float64[] contact_pressure   # contact pressure p_c, Pa (total pressure p_t = p + p_c)
float64[] film_thickness     # film thickness h, m
float32[] film_fraction      # share of the gap the fluid fills, 1 - r (-), single precision, with the mass-conserving cavitation (cavitation = jfo); empty under the paper's condition and in bags of versions without it
