//! `baton certs`: the swarm's certificate authority and one key pair per
//! part, written into one folder (docs/security.md).
//!
//! The folder holds `ca.pem` (the CA certificate every part trusts),
//! `ca.key` (its private key: keep it on the machine that makes
//! certificates, never copy it to a robot), `<name>.pem` + `<name>.key`
//! for each part ([`Identity::name`]: `router`, `world`, `viz`,
//! `agent-K`) and `access.json5`, the access-control rules for every
//! agent certificate in the folder ([`super::access`]). Keys are ECDSA
//! P-256; certificates name the part in their common name (what the
//! access control matches) and carry client and server use (every part
//! both connects and may listen).
//!
//! Issuing again into a folder keeps what is there: the CA is reused
//! (so new agents join an existing swarm), existing key pairs are kept
//! unless `replace` is set, and `access.json5` is rewritten for all agent
//! certificates present. Every file is written to a temporary name and
//! renamed, so an interrupted run leaves no half-written file.

use super::{ACCESS_FILE, CA_CERT, CA_KEY, Identity, SecureError};
use mission_kit::AgentId;
use rcgen::{
    BasicConstraints, CertificateParams, DnType, ExtendedKeyUsagePurpose, IsCa, Issuer, KeyPair,
    KeyUsagePurpose,
};
use std::path::{Path, PathBuf};

/// What [`issue`] did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Issued {
    /// Files written (new or replaced).
    pub written: Vec<PathBuf>,
    /// Key pairs that were there and were kept.
    pub kept: Vec<PathBuf>,
    /// Whether the CA was made now (else an existing one signed).
    pub new_ca: bool,
}

/// Writes a CA (unless `dir` has one) and a key pair for the router, the
/// world, the viz bridges and each of `agents` into `dir` (made if
/// missing), then `access.json5` for every agent certificate in `dir`.
pub fn issue(dir: &Path, agents: &[AgentId], replace: bool) -> Result<Issued, SecureError> {
    std::fs::create_dir_all(dir).map_err(|e| SecureError::io(dir, e))?;
    let mut issued = Issued::default();
    let ca_cert = dir.join(CA_CERT);
    let ca_key = dir.join(CA_KEY);
    let issuer = if ca_cert.exists() || ca_key.exists() {
        load_ca(&ca_cert, &ca_key)?
    } else {
        let key = KeyPair::generate().map_err(SecureError::rcgen("making the CA key"))?;
        let mut params = CertificateParams::new(Vec::<String>::new())
            .map_err(SecureError::rcgen("the CA's parameters"))?;
        params
            .distinguished_name
            .push(DnType::CommonName, "Baton swarm CA");
        params.is_ca = IsCa::Ca(BasicConstraints::Constrained(0));
        params.key_usages = vec![
            KeyUsagePurpose::KeyCertSign,
            KeyUsagePurpose::CrlSign,
            KeyUsagePurpose::DigitalSignature,
        ];
        let cert = (params.self_signed(&key)).map_err(SecureError::rcgen("signing the CA"))?;
        write(&ca_key, &key.serialize_pem(), true)?;
        write(&ca_cert, &cert.pem(), false)?;
        issued.written.extend([ca_key.clone(), ca_cert.clone()]);
        issued.new_ca = true;
        Issuer::new(params, key)
    };
    let mut parts = vec![Identity::Router, Identity::World, Identity::Viz];
    parts.extend(agents.iter().map(|&id| Identity::Agent(id)));
    for who in parts {
        let (cert_path, key_path) = who.files(dir);
        if !replace && cert_path.exists() && key_path.exists() {
            issued.kept.push(cert_path);
            continue;
        }
        let name = who.name();
        let key = KeyPair::generate().map_err(SecureError::rcgen("making a key"))?;
        let mut params = CertificateParams::new(vec![name.clone(), "localhost".to_string()])
            .map_err(SecureError::rcgen("a certificate's parameters"))?;
        params.distinguished_name.push(DnType::CommonName, &name);
        params.key_usages = vec![KeyUsagePurpose::DigitalSignature];
        params.extended_key_usages = vec![
            ExtendedKeyUsagePurpose::ServerAuth,
            ExtendedKeyUsagePurpose::ClientAuth,
        ];
        let cert = (params.signed_by(&key, &issuer))
            .map_err(SecureError::rcgen("signing a certificate"))?;
        write(&key_path, &key.serialize_pem(), true)?;
        write(&cert_path, &cert.pem(), false)?;
        issued.written.extend([key_path, cert_path]);
    }
    let access = dir.join(ACCESS_FILE);
    let all = agents_in(dir)?;
    let text = serde_json::to_string_pretty(&super::access::rules(&all))
        .map_err(|e| SecureError::io(&access, std::io::Error::other(e)))?;
    write(&access, &format!("{}\n", text), false)?;
    issued.written.push(access);
    Ok(issued)
}

/// The agents whose certificate (`agent-K.pem`) is in `dir`, in order.
pub fn agents_in(dir: &Path) -> Result<Vec<AgentId>, SecureError> {
    let mut ids = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| SecureError::io(dir, e))? {
        let entry = entry.map_err(|e| SecureError::io(dir, e))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if let Some(Identity::Agent(id)) = name
            .strip_suffix(".pem")
            .and_then(|stem| stem.parse::<Identity>().ok())
        {
            ids.push(id);
        }
    }
    ids.sort();
    Ok(ids)
}

fn load_ca(cert: &Path, key: &Path) -> Result<Issuer<'static, KeyPair>, SecureError> {
    let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| SecureError::io(p, e));
    let cert_pem = read(cert)?;
    let key = KeyPair::from_pem(&read(key)?).map_err(|e| SecureError::Bad {
        path: key.to_path_buf(),
        reason: format!("not a private key: {e}"),
    })?;
    Issuer::from_ca_cert_pem(&cert_pem, key).map_err(|e| SecureError::Bad {
        path: cert.to_path_buf(),
        reason: format!("not a CA certificate: {e}"),
    })
}

/// Writes `text` to `path` through a temporary file and a rename; a
/// private key is made readable by its owner only.
fn write(path: &Path, text: &str, private: bool) -> Result<(), SecureError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(|e| SecureError::io(&tmp, e))?;
    if private {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&tmp, std::fs::Permissions::from_mode(0o600))
            .map_err(|e| SecureError::io(&tmp, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| SecureError::io(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("baton-certs-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn issues_a_ca_and_every_part_then_adds_agents_to_it() {
        let dir = scratch("issue");
        let first = issue(&dir, &[AgentId(1), AgentId(2)], false).unwrap();
        assert!(first.new_ca);
        for f in [
            "ca.pem",
            "ca.key",
            "router.pem",
            "world.key",
            "viz.pem",
            "agent-2.key",
        ] {
            assert!(dir.join(f).exists(), "{f}");
        }
        let ca = std::fs::read_to_string(dir.join("ca.pem")).unwrap();
        let agent1 = std::fs::read_to_string(dir.join("agent-1.pem")).unwrap();
        let second = issue(&dir, &[AgentId(3)], false).unwrap();
        assert!(!second.new_ca);
        assert_eq!(std::fs::read_to_string(dir.join("ca.pem")).unwrap(), ca);
        assert_eq!(
            std::fs::read_to_string(dir.join("agent-1.pem")).unwrap(),
            agent1
        );
        assert_eq!(
            agents_in(&dir).unwrap(),
            vec![AgentId(1), AgentId(2), AgentId(3)]
        );
        let access = std::fs::read_to_string(dir.join("access.json5")).unwrap();
        assert!(access.contains("agent/3/cmd"), "{access}");
        assert!(access.contains("agent/1/cmd"), "{access}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_broken_ca_is_named() {
        let dir = scratch("broken");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("ca.pem"), "not a certificate").unwrap();
        std::fs::write(dir.join("ca.key"), "not a key").unwrap();
        let e = issue(&dir, &[AgentId(1)], false).unwrap_err().to_string();
        assert!(
            e.contains("ca.key") && e.contains("not a private key"),
            "{e}"
        );
        assert!(!dir.join("agent-1.pem").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
