//! Per-obstacle padding through the Rust client against the real service: a padded sphere
//! swept through the arm is kept outside its padding (`min_distance_m`, measured to the padded
//! surface, stays >= 0), padding an existing obstacle sends it again, and a bad padding is
//! refused by the client.

use std::time::Duration;

use cik_client::{ChainTarget, Client, ObstacleError};
use cik_tests::{IDENTITY, at, start_service, sweep_along_y, wait_stats, with_timeout};

#[test]
fn a_padded_sphere_is_kept_outside_its_padding() {
    with_timeout(Duration::from_secs(60), || {
        let service = start_service("padding", &["--robot", "ur5", "--rate-hz", "500"]);
        let mut c = Client::connect(service.instance()).expect("connect");
        assert!(matches!(
            c.set_padding(1, -0.01),
            Err(ObstacleError::Invalid { id: 1, .. })
        ));
        assert!(matches!(
            c.set_padding(1, f64::NAN),
            Err(ObstacleError::Invalid { id: 1, .. })
        ));
        // Set before the add: nothing is sent yet, the add carries it.
        assert_eq!(c.set_padding(1, 0.05).unwrap(), None);
        let target = [0.35, -0.02, 0.48]; // near the forearm at the start
        let from = [target[0], target[1] - 0.6, target[2]];
        c.add_sphere(1, 0.06, at(from)).unwrap();
        let added = wait_stats(&mut c, Duration::from_secs(3), |s| s.obstacles == 1);
        c.set_goal(ChainTarget::relative([0.0; 3], IDENTITY))
            .unwrap();
        std::thread::sleep(Duration::from_millis(200));
        let closest = sweep_along_y(&mut c, 1, from, 500.0);
        eprintln!("closest approach to the padded surface: {closest} m");
        assert!(
            closest < 0.1,
            "the padded sphere never came near the arm ({closest} m): the test proves nothing"
        );
        // Padding an obstacle that exists sends its shape again.
        let seq = c.set_padding(1, 0.02).unwrap().expect("sent again");
        let s = wait_stats(&mut c, Duration::from_secs(5), |s| {
            s.shapes_applied > added.shapes_applied
        });
        assert_eq!(s.shapes_refused, 0);
        assert_eq!(s.obstacles, 1);
        assert!(seq > 0);
    });
}
