//! The C header's functions are the kernel table's rows and the controller's, for every
//! compiled model and both precisions, and the navigation filter's, and each is a symbol the static library exports (so
//! a row added to the table reaches the header and the library together, or this fails).

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

use skyarm_model::kernel_table::KERNELS;

const CONTROLLER: [&str; 5] = ["controller_size", "controller_align", "controller_init", "controller_set_landed", "controller_step"];

/// The function names the header declares (`TYPE skyarm_...(`).
fn declared(header: &str) -> BTreeSet<String> {
    header
        .lines()
        .filter_map(|l| ["void ", "uint32_t ", "int32_t "].iter().find_map(|t| l.strip_prefix(t)))
        .filter_map(|rest| rest.split_once('(').map(|(name, _)| name.to_string()))
        .collect()
}

#[test]
fn the_header_declares_every_row_of_the_kernel_table_and_the_library_exports_it() {
    skyarm_sim::install_compiled_models!(skyarm_generated);
    let infos: Vec<_> = skyarm_sim::registry::all().iter().map(|m| m.info()).collect();
    let header = skyarm_cli::header::render(&infos);
    let mut want = BTreeSet::new();
    for info in &infos {
        for suffix in ["", "_f32"] {
            for name in KERNELS.iter().map(|k| k.name).chain(CONTROLLER) {
                want.insert(format!("skyarm_{}_{name}{suffix}", info.name));
            }
        }
    }
    for suffix in ["", "_f32"] {
        want.extend(skyarm_capi::navigation::FUNCTIONS.iter().map(|name| format!("skyarm_{name}{suffix}")));
    }
    want.insert("skyarm_navigation_default_settings".into());
    assert_eq!(declared(&header), want, "the header's functions against the kernel table's and the navigation filter's");

    // Built with this test's crate: in deps/ when it was built as this test's dependency, in
    // the profile directory after `cargo build -p skyarm-capi`; the newer is this build's.
    let exe = std::env::current_exe().unwrap();
    let profile = exe.parent().and_then(Path::parent).unwrap().to_path_buf();
    let library = ["deps/libskyarm_capi.a", "libskyarm_capi.a"]
        .iter()
        .map(|p| profile.join(p))
        .filter_map(|p| std::fs::metadata(&p).and_then(|m| m.modified()).ok().map(|t| (t, p)))
        .max()
        .map(|(_, p)| p)
        .unwrap_or_else(|| panic!("no libskyarm_capi.a under {}", profile.display()));
    let nm = Command::new("nm")
        .args(["--defined-only", "-g"])
        .arg(&library)
        .output()
        .unwrap_or_else(|e| panic!("nm {}: {e} (binutils come with gcc: apt-get install gcc)", library.display()));
    assert!(nm.status.success(), "nm {}: {}", library.display(), String::from_utf8_lossy(&nm.stderr));
    let exported: BTreeSet<String> = String::from_utf8_lossy(&nm.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2))
        .filter(|s| s.starts_with("skyarm_"))
        .map(str::to_string)
        .collect();
    let missing: Vec<_> = want.difference(&exported).collect();
    assert!(missing.is_empty(), "declared in the header, not exported by {}: {missing:?}", library.display());
}
