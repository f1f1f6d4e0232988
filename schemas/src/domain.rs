//! Domains: separate sets of iceoryx2 services on one host. A process joins the domain that
//! `$CIK_DOMAIN` names (or the default one), and two domains share no shared memory, no
//! service and no event: the service, its clients and `cik-tunnel` all take their iceoryx2
//! configuration from here.

use std::sync::OnceLock;

use iceoryx2::prelude::{Config, FileName, SemanticString};

/// The environment variable that names the process's domain; unset or empty is the default
/// domain (iceoryx2's own configuration, unchanged).
pub const DOMAIN_ENV: &str = "CIK_DOMAIN";

/// A domain name is longer than 32 bytes or has characters other than `[A-Za-z0-9-]`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("domain `{0}`: a domain name is 1 to 32 characters of A-Z, a-z, 0-9 and '-'")]
pub struct DomainError(pub String);

/// The iceoryx2 configuration of domain `domain` (`None` or `""`: the default domain).
///
/// A named domain's files and segments carry the prefix `cik_<domain>_` instead of
/// iceoryx2's `iox2_`, so no process of another domain finds them. Domain names hold no `_`,
/// so no domain's prefix begins another's.
///
/// # Errors
/// [`DomainError`] if the name is malformed.
pub fn domain_config(domain: Option<&str>) -> Result<Config, DomainError> {
    let mut config = Config::global_config().clone();
    let Some(domain) = domain.filter(|d| !d.is_empty()) else {
        return Ok(config);
    };
    let valid = domain.len() <= 32
        && domain
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-');
    let prefix = format!("cik_{domain}_");
    config.global.prefix = FileName::new(prefix.as_bytes())
        .ok()
        .filter(|_| valid)
        .ok_or_else(|| DomainError(domain.to_string()))?;
    Ok(config)
}

/// The domain `$CIK_DOMAIN` names (`None`: the default domain).
#[must_use]
pub fn process_domain() -> Option<String> {
    std::env::var(DOMAIN_ENV).ok().filter(|d| !d.is_empty())
}

/// The iceoryx2 configuration of this process's domain ([`process_domain`]), read once.
///
/// # Errors
/// [`DomainError`] if `$CIK_DOMAIN` is malformed.
pub fn process_config() -> Result<&'static Config, DomainError> {
    static CONFIG: OnceLock<Result<Config, DomainError>> = OnceLock::new();
    CONFIG
        .get_or_init(|| domain_config(process_domain().as_deref()))
        .as_ref()
        .map_err(Clone::clone)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn domains_get_their_own_prefix_and_bad_names_are_refused() {
        let default = domain_config(None).unwrap();
        assert_eq!(default, *Config::global_config());
        assert_eq!(domain_config(Some("")).unwrap(), default);
        let a = domain_config(Some("far-1")).unwrap();
        assert_eq!(a.global.prefix.as_bytes(), b"cik_far-1_");
        assert_eq!(a.global.root_path(), default.global.root_path());
        for bad in ["a_b", "a/b", "a b", &"x".repeat(33)] {
            assert_eq!(domain_config(Some(bad)), Err(DomainError(bad.to_string())));
        }
    }
}
