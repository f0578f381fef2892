//! `supertwist run` refuses to write into a non-empty directory that it did not create (no
//! `.supertwist` marker), touching nothing there, unless `--force` is given.

mod common;
use common::*;

#[test]
fn a_non_empty_foreign_directory_is_refused_without_force() {
    let dir = scratch("foreign");
    write(&dir, "takeoff.toml", TAKEOFF_3S);
    let theirs = dir.join("theirs");
    std::fs::create_dir_all(&theirs).unwrap();
    write(&theirs, "notes.txt", "do not touch");

    let o = supertwist(&dir, &["run", "takeoff.toml", "--out", "theirs"]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("refusing"), "{err}");
    assert!(err.contains("--force"), "{err}");
    assert!(
        err.contains("theirs"),
        "the message names the directory: {err}"
    );
    let names: Vec<String> = std::fs::read_dir(&theirs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["notes.txt".to_string()], "nothing written");

    supertwist_ok(&dir, &["run", "takeoff.toml", "--out", "theirs", "--force"]);
    assert!(theirs.join("report.html").is_file());
    assert_eq!(
        std::fs::read_to_string(theirs.join("notes.txt")).unwrap(),
        "do not touch"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
