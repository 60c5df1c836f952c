//! The Pioneer 2-DX sonar ring, shared by the tests and the bench (`#[path]`).

use sonarq_map::SonarBeam;

/// The Pioneer 2-DX's eight front sonars (DESIGN.md), 15° wide, 5 m range.
pub fn p2dx_sonars() -> Vec<SonarBeam> {
    [
        (0.075, 0.130, 90.0),
        (0.115, 0.115, 50.0),
        (0.150, 0.080, 30.0),
        (0.170, 0.025, 10.0),
        (0.170, -0.025, -10.0),
        (0.150, -0.080, -30.0),
        (0.115, -0.115, -50.0),
        (0.075, -0.130, -90.0),
    ]
    .into_iter()
    .map(|(x, y, h)| SonarBeam::from_degrees(x, y, h, 15.0, 5.0))
    .collect()
}
