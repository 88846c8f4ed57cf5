//! The attachment that proves who sent a message: the sender's public key
//! and one tag per receiving session.
//!
//! ```text
//! "bt1" | sender key (32 bytes) | n (u16, little endian)
//!       | n × ( receiver id (first 8 bytes of its key) | tag (16 bytes) )
//! ```
//!
//! A tag is the first 16 bytes of HMAC-SHA256 under the pair's key (see
//! [`pair_key`]) of SHA-256(key expression ‖ 0 ‖ payload): the digest is
//! taken once per message, the HMAC once per receiver. Binding the key
//! expression stops a valid message being replayed on another key.

use aws_lc_rs::{constant_time, digest, hmac};

const MAGIC: &[u8; 3] = b"bt1";
/// Bytes of a receiver id (a prefix of its public key).
pub const RECEIVER_ID_LEN: usize = 8;
/// Bytes of a truncated tag (128 bits).
pub const TAG_LEN: usize = 16;
const HEADER_LEN: usize = MAGIC.len() + 32 + 2;
const ENTRY_LEN: usize = RECEIVER_ID_LEN + TAG_LEN;

/// One receiver's id: the first bytes of its public key.
pub fn receiver_id(public: &[u8; 32]) -> [u8; RECEIVER_ID_LEN] {
    let mut id = [0u8; RECEIVER_ID_LEN];
    id.copy_from_slice(&public[..RECEIVER_ID_LEN]);
    id
}

/// The MAC key two sessions share: SHA-256 of a label, the X25519 shared
/// secret and both public keys in byte order (so both ends derive it
/// alike).
pub fn pair_key(shared_secret: &[u8], a: &[u8; 32], b: &[u8; 32]) -> hmac::Key {
    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
    let mut ctx = digest::Context::new(&digest::SHA256);
    ctx.update(b"baton trust v1");
    ctx.update(shared_secret);
    ctx.update(lo);
    ctx.update(hi);
    hmac::Key::new(hmac::HMAC_SHA256, ctx.finish().as_ref())
}

/// SHA-256 of the key expression and the payload.
pub fn message_digest(key: &str, payload: &[u8]) -> digest::Digest {
    let mut ctx = digest::Context::new(&digest::SHA256);
    ctx.update(key.as_bytes());
    ctx.update(&[0]);
    ctx.update(payload);
    ctx.finish()
}

fn tag(pair: &hmac::Key, digest: &digest::Digest) -> [u8; TAG_LEN] {
    let full = hmac::sign(pair, digest.as_ref());
    let mut tag = [0u8; TAG_LEN];
    tag.copy_from_slice(&full.as_ref()[..TAG_LEN]);
    tag
}

/// Writes the attachment of a message with `digest` from `sender` for
/// each `(receiver key, pair key)`.
pub fn write<'a>(
    sender: &[u8; 32],
    digest: &digest::Digest,
    receivers: impl ExactSizeIterator<Item = (&'a [u8; 32], &'a hmac::Key)>,
) -> Vec<u8> {
    let n = receivers.len().min(u16::MAX as usize);
    let mut out = Vec::with_capacity(HEADER_LEN + n * ENTRY_LEN);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(sender);
    out.extend_from_slice(&(n as u16).to_le_bytes());
    for (public, pair) in receivers.take(n) {
        out.extend_from_slice(&receiver_id(public));
        out.extend_from_slice(&tag(pair, digest));
    }
    out
}

/// An attachment read back: whose it claims to be and its tags.
#[derive(Debug)]
pub struct Attachment<'a> {
    pub sender: [u8; 32],
    entries: &'a [u8],
}

impl<'a> Attachment<'a> {
    /// Reads an attachment; `None` if it is not one (wrong magic or length).
    pub fn read(bytes: &'a [u8]) -> Option<Attachment<'a>> {
        let rest = bytes.strip_prefix(MAGIC.as_slice())?;
        let (sender, rest) = rest.split_first_chunk::<32>()?;
        let (n, entries) = rest.split_first_chunk::<2>()?;
        let n = u16::from_le_bytes(*n) as usize;
        (entries.len() == n * ENTRY_LEN).then_some(Attachment {
            sender: *sender,
            entries,
        })
    }

    /// Whether the tag for `receiver` verifies under `pair`; `None` if the
    /// attachment has no tag for that receiver.
    pub fn verify(
        &self,
        receiver: &[u8; 32],
        pair: &hmac::Key,
        digest: &digest::Digest,
    ) -> Option<bool> {
        let id = receiver_id(receiver);
        let entry = self
            .entries
            .chunks_exact(ENTRY_LEN)
            .find(|e| e[..RECEIVER_ID_LEN] == id)?;
        let expected = tag(pair, digest);
        Some(constant_time::verify_slices_are_equal(&entry[RECEIVER_ID_LEN..], &expected).is_ok())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_what_it_writes_and_refuses_any_other_length() {
        let sender = [1u8; 32];
        let receiver = [2u8; 32];
        let pair = pair_key(b"secret", &sender, &receiver);
        let d = message_digest("baton/t/world/tick", b"payload");
        let bytes = write(&sender, &d, [(&receiver, &pair)].into_iter());
        assert_eq!(bytes.len(), HEADER_LEN + ENTRY_LEN);
        let a = Attachment::read(&bytes).unwrap();
        assert_eq!(a.sender, sender);
        assert_eq!(a.verify(&receiver, &pair, &d), Some(true));
        assert_eq!(a.verify(&[3u8; 32], &pair, &d), None);
        let other = message_digest("baton/t/agent/1/cmd", b"payload");
        assert_eq!(
            a.verify(&receiver, &pair, &other),
            Some(false),
            "another key"
        );
        for cut in 0..bytes.len() {
            assert!(Attachment::read(&bytes[..cut]).is_none(), "{cut} bytes");
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(Attachment::read(&longer).is_none());
    }

    #[test]
    fn both_ends_derive_the_same_pair_key() {
        let (a, b) = ([5u8; 32], [9u8; 32]);
        let d = message_digest("k", b"p");
        let one = write(&a, &d, [(&b, &pair_key(b"s", &a, &b))].into_iter());
        let two = write(&a, &d, [(&b, &pair_key(b"s", &b, &a))].into_iter());
        assert_eq!(one, two);
    }
}
