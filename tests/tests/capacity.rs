//! Every shipped robot fits the fixed capacities of the wire messages.

use cik_engine::Robot;
use cik_schemas::{MAX_CHAINS, MAX_DOF};
use cik_tests::{robot_names, robots_dir};

#[test]
fn every_robot_fits_the_message_capacities() {
    let names = robot_names();
    assert_eq!(names, ["hubo8", "iiwa7", "jaco7", "sawyer", "ur5"]);
    for name in names {
        let robot = Robot::from_dir(&robots_dir().join(&name)).unwrap();
        assert!(
            robot.model.dof() <= MAX_DOF,
            "{name}: {} dof",
            robot.model.dof()
        );
        assert!(robot.model.chains().len() <= MAX_CHAINS, "{name}");
    }
}
