//! Timestamp lists agree with their images: empty, duplicate, missing and unstamped images.

use std::path::Path;
use std::process::Command;

use georay::project::{check_image_folder, read_image_times, ImageTime};

fn list(dir: &Path, text: &str) -> std::path::PathBuf {
    let path = dir.join("times.csv");
    std::fs::write(&path, text).unwrap();
    path
}

fn error_of(dir: &Path, text: &str) -> String {
    let path = list(dir, text);
    let e = read_image_times(&path).expect_err(text).to_string();
    assert!(e.contains("times.csv"), "names the file: {e}");
    e
}

#[test]
fn project_times_empty_and_duplicate_lists_are_errors_naming_the_lines() {
    let dir = tempfile::tempdir().unwrap();
    for text in ["", "# image,time_s\n", "\n\n"] {
        assert!(error_of(dir.path(), text).contains("no 'image name, time_s' line"), "{text:?}");
    }
    let e = error_of(dir.path(), "a.png,1.0\nb.png,2.0\na.png,3.0\n");
    assert!(e.contains("(record 2)") && e.contains("'a.png' is listed twice (line 1 too)"), "{e}");
    let e = error_of(dir.path(), "a.png,1.0\nb.png,1.0\n");
    assert!(e.contains("line 2") && e.contains("'b.png'") && e.contains("'a.png'"), "{e}");
    let ok = list(dir.path(), "a.png,1.0\nb.png 2.5\n");
    assert_eq!(read_image_times(&ok).unwrap().len(), 2);
}

#[test]
fn project_times_against_the_folder_missing_is_an_error_unstamped_is_counted() {
    let dir = tempfile::tempdir().unwrap();
    let images = dir.path().join("images");
    std::fs::create_dir(&images).unwrap();
    for name in ["a.png", "b.png", "c.jpg", "notes.txt", ".hidden.png"] {
        std::fs::write(images.join(name), b"").unwrap();
    }
    let times = |names: &[&str]| -> Vec<ImageTime> {
        names.iter().enumerate().map(|(i, n)| ImageTime { image: (*n).into(), time_s: i as f64 }).collect()
    };
    let stamps = dir.path().join("times.csv");
    // More stamps than images: the missing ones are named.
    let more: Vec<&str> =
        vec!["a.png", "b.png", "c.jpg", "d.png", "e.png", "f.png", "g.png", "h.png", "i.png", "j.png"];
    let e = check_image_folder(&stamps, &images, &times(&more)).unwrap_err().to_string();
    assert!(e.contains("times.csv") && e.contains("7 of 10 stamps name images not in"), "{e}");
    assert!(e.contains("d.png, e.png, f.png, g.png, h.png and 2 more"), "{e}");
    // Fewer stamps than images: the unstamped images are left out, counted and named.
    let check = check_image_folder(&stamps, &images, &times(&["b.png"])).unwrap();
    assert_eq!(check.unstamped, vec!["a.png".to_string(), "c.jpg".to_string()]);
    assert!(check_image_folder(&stamps, &images, &times(&["a.png", "b.png", "c.jpg"])).unwrap().unstamped.is_empty());
}

#[test]
fn project_times_cli_refuses_a_list_naming_missing_images() {
    let dir = tempfile::tempdir().unwrap();
    let sim = crate::common::tiny_sim(dir.path());
    let georay = env!("CARGO_BIN_EXE_georay");
    // One image of the first camera is deleted: its stamp now names nothing.
    let camera = std::fs::read_dir(sim.join("cameras")).unwrap().next().unwrap().unwrap().path();
    let mut pngs: Vec<_> = std::fs::read_dir(&camera).unwrap().map(|e| e.unwrap().path()).collect();
    pngs.sort();
    let gone = pngs.iter().find(|p| p.extension().is_some_and(|e| e == "png")).unwrap();
    std::fs::remove_file(gone).unwrap();
    let out = Command::new(georay)
        .args(["backproject", sim.join("project.toml").to_str().unwrap(), "--point", "10,0,1"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    let name = gone.file_name().unwrap().to_string_lossy();
    assert!(stderr.contains("1 of") && stderr.contains(&*name), "{stderr}");
}
