//! The worlds shipped inside the binary, so `--world complex.ron` works from any folder.

/// `(file name, RON text)` of every bundled world.
pub const BUNDLED: &[(&str, &str)] = &[
    ("simple.ron", include_str!("../../worlds/simple.ron")),
    ("complex.ron", include_str!("../../worlds/complex.ron")),
    ("tiny.ron", include_str!("../../worlds/tiny.ron")),
    ("orchard.ron", include_str!("../../worlds/orchard.ron")),
    ("quarry.ron", include_str!("../../worlds/quarry.ron")),
    ("crossing.ron", include_str!("../../worlds/crossing.ron")),
    ("corridor.ron", include_str!("../../worlds/corridor.ron")),
    ("farmyard.ron", include_str!("../../worlds/farmyard.ron")),
    ("meadow.ron", include_str!("../../worlds/meadow.ron")),
    (
        "sand-quarry.ron",
        include_str!("../../worlds/sand-quarry.ron"),
    ),
    (
        "complex-dynamic.ron",
        include_str!("../../worlds/complex-dynamic.ron"),
    ),
];

/// The RON text of a bundled world, by file name with or without `.ron`.
pub fn bundled(name: &str) -> Option<&'static str> {
    let stem = name.strip_suffix(".ron").unwrap_or(name);
    BUNDLED
        .iter()
        .find(|(file, _)| file.strip_suffix(".ron") == Some(stem))
        .map(|(_, text)| *text)
}
