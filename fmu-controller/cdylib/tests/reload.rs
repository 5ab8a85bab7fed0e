//! Loading and unloading the library must not strand heap memory (the check is shared by the
//! FMU crates: tests/rust/reload.rs at the workspace root).

#![cfg(all(target_os = "linux", target_env = "gnu"))]

#[path = "../../../tests/rust/reload.rs"]
mod reload;

#[test]
fn reloading_the_library_strands_no_heap_memory() {
    reload::assert_reloading_strands_no_heap_memory(
        "fmu_controller_cdylib",
        "{befdcc47-cbae-4974-8bae-e17875dc71e4}",
    );
}
