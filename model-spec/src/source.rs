//! Reading the files a spec names: the spec itself and the URDF it refers to. Only a regular
//! file of at most [`MAX_FILE_BYTES`] is read; anything else (a directory, a FIFO, a device
//! such as /dev/zero, a file the size of a disk) is refused before a byte is read, so that a
//! wrong path fails at once instead of hanging or filling memory.

use std::io::Read;
use std::path::Path;

/// The largest spec or URDF read, bytes (16 MiB: the largest published robot URDFs, with
/// inline meshes' names and comments, are a few hundred KB).
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// Why a file was not read, as its message says it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReadError(pub String);

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The UTF-8 text of the regular file at `path`, `what` ("spec", "URDF") naming it in the
/// messages.
pub fn read_text(path: &Path, what: &str) -> Result<String, ReadError> {
    let fail = |m: String| ReadError(m);
    let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read the {what}: {e}")))?;
    if !meta.is_file() {
        let kind = if meta.is_dir() { "a directory" } else { "not a regular file (a FIFO, socket or device)" };
        return Err(fail(format!("the {what} path is {kind}: give the path of a {what} file")));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(fail(format!(
            "the {what} file has {} bytes, more than the {} MiB a {what} may have",
            meta.len(),
            MAX_FILE_BYTES >> 20
        )));
    }
    let file = std::fs::File::open(path).map_err(|e| fail(format!("cannot read the {what}: {e}")))?;
    // The cap holds even for a file that grows while it is read.
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(|e| fail(format!("cannot read the {what}: {e}")))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(fail(format!("the {what} file grew past the {} MiB a {what} may have while it was read", MAX_FILE_BYTES >> 20)));
    }
    String::from_utf8(bytes).map_err(|e| fail(format!("the {what} is not UTF-8 text: {e}")))
}

/// FNV-1a, 64 bit: stable across platforms and Rust versions, unlike `DefaultHasher`.
pub fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_what_is_not_a_regular_file_at_once() {
        let dir = std::env::temp_dir().join(format!("skyarm-source-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = read_text(&dir, "spec").unwrap_err();
        assert!(e.0.contains("a directory"), "{e}");
        // /dev/zero would never end; it is refused without a read.
        let e = read_text(Path::new("/dev/zero"), "URDF").unwrap_err();
        assert!(e.0.contains("not a regular file"), "{e}");
        let fifo = dir.join("fifo");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success());
        if made {
            // Opening a FIFO with no writer blocks: the metadata check must come first.
            let e = read_text(&fifo, "spec").unwrap_err();
            assert!(e.0.contains("not a regular file"), "{e}");
        }
        let big = dir.join("big.yaml");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(MAX_FILE_BYTES + 1).unwrap();
        let e = read_text(&big, "spec").unwrap_err();
        assert!(e.0.contains("more than the 16 MiB"), "{e}");
        std::fs::write(&big, "name: x\n").unwrap();
        assert_eq!(read_text(&big, "spec").unwrap(), "name: x\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_spec_whose_urdf_is_a_device_is_refused_at_its_field() {
        let rotors = "rotors:\n  k_f: 3.29e-5\n  k_d: 5.06e-7\n  u_min: 1.0e4\n  u_max: 4.77e5\n  star: {count: 6, radius: 0.39, tilt: 0.349, height: 0.0, phase: 0.0}\n";
        let spec = format!("name: x\nurdf: {{file: /dev/zero, base_link: a, tip_link: b}}\n{rotors}");
        let errors = crate::parse_str(&spec, "/tmp/x.yaml").unwrap_err();
        let found = errors.0.iter().find(|e| e.message.contains("not a regular file"));
        assert!(found.is_some_and(|e| e.line == 2), "{errors}");
    }
}
