//! The coefficients of RODAS4 (Hairer and Wanner, Solving ODEs II, section
//! IV.7), as published, in the "transformed" form in which stage `i` solves
//! `W k_i = f(u_i) + sum_j C_ij k_j / h + h d_i df/dt`, with
//! `u_i = y + sum_j A_ij k_j` and `W = I/(h gamma) - J`.

/// The diagonal of the stage matrix: every stage solves with `I/(h gamma) - J`.
pub(super) const GAMMA: f64 = 0.25;
/// The stage points: `u_i = y + sum_j A_ij k_j`.
pub(super) const A: [[f64; 5]; 6] = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [1.544, 0.0, 0.0, 0.0, 0.0],
    [0.9466785280815826, 0.2557011698983284, 0.0, 0.0, 0.0],
    [
        3.314825187068521,
        2.896124015972201,
        0.9986419139977817,
        0.0,
        0.0,
    ],
    [
        1.221224509226641,
        6.019134481288629,
        12.53708332932087,
        -0.687886036105895,
        0.0,
    ],
    [
        1.221224509226641,
        6.019134481288629,
        12.53708332932087,
        -0.687886036105895,
        1.0,
    ],
];
/// The stage increments' coupling: `sum_j C_ij k_j / h` in stage `i`.
pub(super) const C: [[f64; 5]; 6] = [
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [-5.6688, 0.0, 0.0, 0.0, 0.0],
    [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0],
    [
        -0.1073529058151375,
        -9.594562251023355,
        -20.47028614809616,
        0.0,
        0.0,
    ],
    [
        7.496443313967647,
        -10.24680431464352,
        -33.99990352819905,
        11.7089089320616,
        0.0,
    ],
    [
        8.083246795921522,
        -7.981132988064893,
        -31.52159432874371,
        16.31930543123136,
        -6.058818238834054,
    ],
];
/// The stages' times, as fractions of the step.
pub(super) const NODES: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
/// The `df/dt` term of stage `i`: `h d_i df/dt`.
pub(super) const D: [f64; 6] = [0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0];
/// The dense output's two coefficient vectors, from the stage increments.
pub(super) const DENSE: [[f64; 6]; 2] = [
    [
        10.12623508344586,
        -7.487995877610167,
        -34.80091861555747,
        -7.992771707568823,
        1.025137723295662,
        0.0,
    ],
    [
        -0.6762803392801253,
        6.087714651680015,
        16.43084320892478,
        24.76722511418386,
        -6.594389125716872,
        0.0,
    ],
];
