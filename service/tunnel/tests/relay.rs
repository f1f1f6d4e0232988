//! The relay without the network: the real service in one iceoryx2 domain, a client in
//! another (this process's default one), and the two sides of a tunnel joined by an
//! in-process link. What the client sees must be what the service published.

use std::sync::mpsc::SyncSender;
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

use cik_client::{ChainTarget, Client, ServiceProcess};
use cik_schemas::{ServiceKind, ServiceName, domain_config};
use cik_tunnel::{Frame, Link, Side, Tunnel};

/// Hands every frame to the other side's inbox, as the network would.
#[derive(Default)]
struct Wire(OnceLock<SyncSender<Frame>>);

impl Link for Wire {
    fn send(&self, kind: ServiceKind, tag: &'static str, bytes: &[u8]) {
        if let Some(inbox) = self.0.get() {
            let _ = inbox.send(Frame {
                kind,
                tag: tag.to_string(),
                bytes: bytes.to_vec(),
            });
        }
    }
}

#[test]
fn a_client_in_another_domain_is_answered_through_the_relay() {
    let far = format!("relay-{}", std::process::id());
    let service = ServiceProcess::builder()
        .domain(&far)
        .args(["--robot", "ur5"])
        .start()
        .expect("the service (CIK_SERVICE_BIN)");
    let name = ServiceName::new(service.instance()).unwrap();
    let (to_client, to_service) = (Arc::new(Wire::default()), Arc::new(Wire::default()));
    let far_side = Tunnel::start(
        Side::Service,
        &name,
        &domain_config(Some(&far)).unwrap(),
        to_client.clone(),
    )
    .unwrap();
    let near_side = Tunnel::start(
        Side::Client,
        &name,
        &domain_config(None).unwrap(),
        to_service.clone(),
    )
    .unwrap();
    let _ = to_client.0.set(near_side.inbox());
    let _ = to_service.0.set(far_side.inbox());

    let deadline = Instant::now() + Duration::from_secs(30);
    let mut c = loop {
        match Client::connect_remote_with_timeout(service.instance(), Duration::from_secs(2)) {
            Ok(c) => break c,
            Err(e) => assert!(Instant::now() < deadline, "no connection: {e}"),
        }
    };
    assert_eq!(c.robot_info().dof(), 6);
    let seq = c
        .set_goal(ChainTarget::relative(
            [0.02, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ))
        .unwrap();
    let s = c.wait_for_goal(seq, Duration::from_secs(10)).unwrap();
    assert!(s.goal_seq >= seq);
    assert!(s.q().iter().all(|v| v.is_finite()));
}
