//! Figures: PNGs decode with the expected size and carry the data colours, SVGs carry the
//! labels, writes leave no temporary files, and bad data never panics.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use wetjam::report::plot::{
    font, force_curve_plot, write_panels, write_plot, Band, Corner, FigureError, Inset, Marker,
    Plot, PowerLaw, Rgb, Series, SeriesStyle, PLOT_SIZE,
};

struct Image {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Image {
    fn pixel(&self, x: u32, y: u32) -> (u8, u8, u8) {
        let i = (y as usize * self.width as usize + x as usize) * 3;
        (self.rgb[i], self.rgb[i + 1], self.rgb[i + 2])
    }
    fn count(&self, c: Rgb) -> usize {
        self.rgb
            .chunks(3)
            .filter(|p| p[0] == c.0 && p[1] == c.1 && p[2] == c.2)
            .count()
    }
    fn distinct(&self) -> usize {
        self.rgb
            .chunks(3)
            .map(|p| (p[0], p[1], p[2]))
            .collect::<HashSet<_>>()
            .len()
    }
    /// Dark (text-like) pixels in the rows `y0..y1`.
    fn dark_in_rows(&self, y0: u32, y1: u32) -> usize {
        (y0..y1.min(self.height))
            .flat_map(|y| (0..self.width).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let (r, g, b) = self.pixel(x, y);
                (r as u32 + g as u32 + b as u32) < 200
            })
            .count()
    }
}

fn decode(path: &Path) -> Image {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    buf.truncate(info.buffer_size());
    Image {
        width: info.width,
        height: info.height,
        rgb: buf,
    }
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn out_dir() -> tempfile::TempDir {
    // Set WETJAM_FIGURES_KEEP to a directory to keep the figures for inspection.
    match std::env::var_os("WETJAM_FIGURES_KEEP") {
        Some(d) => {
            std::fs::create_dir_all(&d).unwrap();
            tempfile::Builder::new()
                .prefix("figures-")
                .disable_cleanup(true)
                .tempdir_in(d)
                .unwrap()
        }
        None => tempfile::tempdir().unwrap(),
    }
}

/// A `G(phi)`-like plot: two `Gamma_s`, open markers at inflection points, error bars, a
/// vertical line, a band and a power-law guide.
fn modulus_plot() -> Plot {
    let phi: Vec<f64> = (0..20).map(|i| 0.60 + 0.004 * i as f64).collect();
    let dry: Vec<f64> = phi.iter().map(|p| 0.3 * (p - 0.595f64).sqrt()).collect();
    let wet: Vec<f64> = phi
        .iter()
        .map(|p| 0.02 + 0.25 * (p - 0.59f64).powf(0.7))
        .collect();
    let mut plot = Plot::new("Shear modulus G", "packing fraction φ", "G / kₙ");
    plot.series = vec![
        Series::markers("Γₛ = 0", phi.clone(), dry.clone())
            .with_style(SeriesStyle::LineMarkers)
            .with_yerr(vec![0.003; phi.len()])
            .with_color(Rgb::BLUE),
        Series::markers("Γₛ = 3e-3", phi.clone(), wet.clone())
            .with_marker(Marker::Square)
            .with_color(Rgb::RED),
        Series::markers("inflection", vec![phi[5], phi[14]], vec![wet[5], wet[14]])
            .with_marker(Marker::Triangle)
            .with_color(Rgb(44, 160, 44))
            .open(),
    ];
    plot.vlines = vec![(0.64, "φ_J".into())];
    plot.bands = vec![Band {
        from: 0.60,
        to: 0.62,
        color: Rgb(255, 127, 14),
        label: "near φ_c".into(),
    }];
    plot.guides = vec![PowerLaw {
        label: "∝ (φ − φ_c)^(1/2)".into(),
        exponent: 0.5,
        anchor: (0.6, 0.02),
        x_span: (0.6, 0.68),
    }];
    plot.legend = Some(Corner::LowerRight);
    plot
}

#[test]
fn plot_png_and_svg() {
    let dir = out_dir();
    let stem = dir.path().join("g_phi");
    let paths = write_plot(&modulus_plot(), &stem).expect("write");
    assert_eq!(
        paths,
        vec![dir.path().join("g_phi.png"), dir.path().join("g_phi.svg")]
    );

    let img = decode(&paths[0]);
    assert_eq!((img.width, img.height), PLOT_SIZE);
    assert!(img.distinct() > 20, "only {} colours", img.distinct());
    assert!(img.count(Rgb::BLUE) > 200, "blue series missing");
    assert!(img.count(Rgb::RED) > 100, "red markers missing");
    assert!(img.count(Rgb(44, 160, 44)) > 20, "open markers missing");
    // Open markers are white inside: the centre of a hollow triangle is not green.
    assert!(img.count(Rgb(255, 255, 255)) > img.rgb.len() / 6);

    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    assert!(svg.starts_with("<svg"));
    assert!(svg.trim_end().ends_with("</svg>"));
    for label in [
        "Shear modulus G",
        "packing fraction φ",
        "G / kₙ",
        "Γₛ = 0",
        "Γₛ = 3e-3",
        "inflection",
        "φ_J",
        "near φ_c",
    ] {
        assert!(svg.contains(label), "SVG lacks {label:?}");
    }
    assert!(svg.contains("(1/2)"), "SVG lacks the guide label");
    assert_eq!(files_in(dir.path()), ["g_phi.png", "g_phi.svg"]);
}

#[test]
fn log_log_with_power_law_guide() {
    let dir = out_dir();
    let p: Vec<f64> = (0..15).map(|i| 1e-5 * 10f64.powf(i as f64 / 4.0)).collect();
    let g: Vec<f64> = p
        .iter()
        .map(|p| 0.4 * p.sqrt() * (1.0 + 0.1 * (p * 1e4).ln().sin()))
        .collect();
    let mut plot = Plot::new("G against P", "P", "G");
    plot.log_x = true;
    plot.log_y = true;
    plot.series =
        vec![Series::markers("Γₛ = 0", p.clone(), g).with_style(SeriesStyle::LineMarkers)];
    plot.guides = vec![PowerLaw {
        label: "G ∝ P^(1/2)".into(),
        exponent: 0.5,
        anchor: (1e-4, 1e-2),
        x_span: (1e-5, 1e-2),
    }];
    plot.legend = Some(Corner::UpperLeft);
    let paths = write_plot(&plot, &dir.path().join("g_p")).unwrap();
    let img = decode(&paths[0]);
    assert!(img.count(Rgb::BLACK) > 300, "guide or axes missing");
    assert!(img.count(wetjam::report::plot::PALETTE[0]) > 300);
    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    for label in ["G ∝ P^(1/2)", "10⁻⁴", "10⁻²"] {
        assert!(svg.contains(label), "SVG lacks {label:?}");
    }
}

#[test]
fn lines_are_clipped_to_fixed_ranges() {
    let dir = out_dir();
    let mut plot = Plot::new("", "", "");
    plot.x_range = Some((0.0, 1.0));
    plot.y_range = Some((0.0, 1.0));
    plot.series = vec![
        Series::line("", vec![-10.0, 10.0], vec![-10.0, 10.0]).with_color(Rgb::RED),
        Series::markers("", vec![5.0, 0.5], vec![0.5, 5.0]).with_color(Rgb::BLUE),
    ];
    plot.vlines = vec![(3.0, "outside".into())];
    let paths = write_plot(&plot, &dir.path().join("clip")).unwrap();
    let img = decode(&paths[0]);
    assert!(img.count(Rgb::RED) > 500, "diagonal missing");
    assert_eq!(img.count(Rgb::BLUE), 0, "markers outside the ranges drawn");
    // Nothing red in the top rows or the right margin, where a clamped line would run.
    let red = |x: u32, y: u32| img.pixel(x, y) == (Rgb::RED.0, Rgb::RED.1, Rgb::RED.2);
    assert!((0..img.width).all(|x| (0..8).all(|y| !red(x, y))));
    assert!((0..img.height).all(|y| (img.width - 8..img.width).all(|x| !red(x, y))));
    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    assert!(!svg.contains("outside"));
}

#[test]
fn text_is_drawn_when_a_font_is_available() {
    let dejavu = Path::new("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf");
    if std::env::var_os("WETJAM_FONT").is_none() && dejavu.exists() {
        assert_eq!(font(), Some(dejavu));
    }
    if font().is_none() {
        eprintln!("no font: text check skipped");
        return;
    }
    let dir = out_dir();
    let mut plot = Plot::new("A title in the top strip", "x", "y");
    plot.series = vec![Series::line("", vec![0.0, 1.0], vec![0.0, 1.0])];
    let paths = write_plot(&plot, &dir.path().join("text")).unwrap();
    let img = decode(&paths[0]);
    // The caption sits in the top 40 rows, above the plotting area.
    assert!(img.dark_in_rows(0, 40) > 100, "no caption pixels");
}

/// Runs only as a child of `png_without_font_still_draws`, with an unloadable font.
#[test]
fn no_font_child() {
    let Some(dir) = std::env::var_os("WETJAM_FIGURES_CHILD") else {
        return;
    };
    assert_eq!(font(), None);
    let mut plot = modulus_plot();
    plot.title = "A title in the top strip".into();
    let paths = write_plot(&plot, &Path::new(&dir).join("nofont")).expect("drawn without a font");
    let img = decode(&paths[0]);
    assert_eq!((img.width, img.height), PLOT_SIZE);
    assert!(img.count(Rgb::BLUE) > 200);
    assert_eq!(img.dark_in_rows(0, 30), 0, "text drawn without a font?");
    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    assert!(svg.contains("A title in the top strip") && svg.contains("Γₛ = 0"));
}

#[test]
fn png_without_font_still_draws() {
    if std::env::var_os("WETJAM_FIGURES_CHILD").is_some() {
        return;
    }
    let dir = out_dir();
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "no_font_child",
            "--test-threads=1",
            "--nocapture",
        ])
        .env("WETJAM_FONT", dir.path().join("missing.ttf"))
        .env("WETJAM_FIGURES_CHILD", dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "child failed:\n{stdout}\n{stderr}");
    assert!(stdout.contains("1 passed"), "child did not run:\n{stdout}");
    assert!(stderr.contains("no TrueType font"), "no warning:\n{stderr}");
    assert!(dir.path().join("nofont.png").exists());
}

#[test]
fn panels_grid() {
    let dir = out_dir();
    let r: Vec<f64> = (0..200).map(|i| 0.9 + 0.003 * i as f64).collect();
    let panels: Vec<Plot> = [0.0, 3e-3, 3e-2]
        .iter()
        .enumerate()
        .map(|(k, &gs)| {
            let delta_0 = 2.0 * std::f64::consts::PI * gs;
            let mut p = Plot::new(format!("Γₛ = {gs}"), "r / d", "g(r)");
            p.series = (0..3)
                .map(|j| {
                    let w = 0.01 + 0.01 * j as f64;
                    let g = r
                        .iter()
                        .map(|x| 1.0 + 10.0 * (-((x - 1.0 + delta_0) / w).powi(2)).exp())
                        .collect();
                    Series::line(format!("φ = 0.6{}", 4 + j), r.clone(), g)
                })
                .collect();
            p.vlines = vec![(1.0, "r = d".into()), (1.0 - delta_0, "r = d − δ₀".into())];
            p.log_y = k == 2;
            p
        })
        .collect();
    let paths = write_panels(&panels, 2, &dir.path().join("g_r"), "Pair correlation").unwrap();
    let img = decode(&paths[0]);
    assert_eq!(
        (img.width, img.height),
        (2 * PLOT_SIZE.0, 2 * PLOT_SIZE.1 + 50)
    );
    // The empty fourth cell stays white.
    let (w, h) = (img.width, img.height);
    assert!((w / 2 + 20..w - 20).all(|x| img.pixel(x, h - 50) == (255, 255, 255)));
    assert!(img.count(wetjam::report::plot::PALETTE[0]) > 300);
    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    for label in ["Pair correlation", "Γₛ = 0.003", "r = d − δ₀", "φ = 0.66"] {
        assert!(svg.contains(label), "SVG lacks {label:?}");
    }
    // Columns are clamped to the number of panels.
    let one = write_panels(&panels[..1], 0, &dir.path().join("one"), "").unwrap();
    assert_eq!((decode(&one[0]).width, decode(&one[0]).height), PLOT_SIZE);
    let wide = write_panels(&panels, 10, &dir.path().join("wide"), "").unwrap();
    assert_eq!(decode(&wide[0]).width, 3 * PLOT_SIZE.0);
    assert_eq!(
        files_in(dir.path()),
        ["g_r.png", "g_r.svg", "one.png", "one.svg", "wide.png", "wide.svg"]
    );
}

/// Paper's static force law, Gamma_s = 3e-3, V_b from d_c = 5e-4 at theta = 0.
type Branch = Vec<(f64, f64)>;

fn force_branches() -> (Branch, Branch, f64, f64) {
    let f0 = 2.0 * std::f64::consts::PI * 3e-3;
    let d_c: f64 = 5e-4;
    let v_b = d_c * d_c * d_c;
    let tail = |s: f64| -f0 / (1.0 + 1.05 * s / v_b.sqrt() + 2.5 * s * s / v_b);
    let mut approach = Vec::new();
    let mut separation = Vec::new();
    let n = 2000;
    for i in 0..=n {
        let delta = -2e-3 + 0.052 * i as f64 / n as f64;
        approach.push((delta, if delta >= 0.0 { delta - f0 } else { 0.0 }));
    }
    // The tail needs fine sampling: it is d_c wide.
    for i in 0..=n {
        let delta = -2e-3 + 0.052 * i as f64 / n as f64;
        let f = if delta >= 0.0 {
            delta - f0
        } else if -delta <= d_c {
            tail(-delta)
        } else {
            0.0
        };
        separation.push((delta, f));
    }
    for i in 0..=200 {
        let s = d_c * i as f64 / 200.0;
        separation.push((-s, tail(s)));
    }
    separation.sort_by(|a, b| a.0.total_cmp(&b.0));
    (approach, separation, f0, d_c)
}

#[test]
fn force_curve() {
    let (approach, separation, delta_0, d_c) = force_branches();
    let plot = force_curve_plot(&approach, &separation, delta_0, d_c);
    assert_eq!(plot.series.len(), 2);
    assert_eq!(plot.series[0].color, Some(Rgb::RED));
    assert_eq!(plot.series[1].color, Some(Rgb::BLUE));
    let inset = plot.inset.as_ref().expect("inset on the tail");
    let (a, b) = inset.plot.x_range.unwrap();
    assert!(a <= -d_c && b >= 0.0 && b - a < 0.01);

    let dir = out_dir();
    let paths = write_plot(&plot, &dir.path().join("force")).unwrap();
    let img = decode(&paths[0]);
    assert!(img.count(Rgb::RED) > 300);
    assert!(img.count(Rgb::BLUE) > 300);
    // The inset (lower right of the plotting area) shows both branches.
    let lower_right = |c: Rgb| {
        (img.height / 2..img.height)
            .flat_map(|y| (img.width / 2..img.width).map(move |x| (x, y)))
            .filter(|&(x, y)| img.pixel(x, y) == (c.0, c.1, c.2))
            .count()
    };
    assert!(lower_right(Rgb::BLUE) > 100 && lower_right(Rgb::RED) > 50);
    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    for label in ["approach", "separation", "Δ = δ₀", "Δ = −d_c"] {
        assert!(svg.contains(label), "SVG lacks {label:?}");
    }
    // Bad parameters still give a drawable plot.
    let p = force_curve_plot(&[], &[], f64::NAN, -1.0);
    assert!(p.inset.is_none());
    write_plot(&p, &dir.path().join("force_bad")).unwrap();
}

#[test]
fn bad_data_does_not_panic() {
    let dir = out_dir();
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    let cases: Vec<(&str, Plot)> = vec![
        ("empty", Plot::new("", "", "")),
        ("empty_series", {
            let mut p = Plot::new("empty series", "x", "y");
            p.series = vec![
                Series::line("none", vec![], vec![]),
                Series::markers("none2", vec![], vec![]),
            ];
            p
        }),
        ("single", {
            let mut p = Plot::new("single", "x", "y");
            p.series = vec![Series::line("one", vec![0.5], vec![2.0]).with_yerr(vec![0.1])];
            p
        }),
        ("single_zero", {
            let mut p = Plot::new("single at zero", "x", "y");
            p.series = vec![Series::markers("zero", vec![0.0], vec![0.0])];
            p
        }),
        ("nonfinite", {
            let mut p = Plot::new("nan and inf", "x", "y");
            p.series = vec![Series::line(
                "mixed",
                vec![0.0, 1.0, nan, 3.0, inf, 5.0],
                vec![1.0, nan, 2.0, 3.0, 4.0, -inf],
            )
            .with_style(SeriesStyle::LineMarkers)
            .with_yerr(vec![nan, 0.1, inf, -0.2, 0.0, 1.0])];
            p.vlines = vec![(nan, "nan line".into())];
            p.hlines = vec![(inf, "inf line".into())];
            p.guides = vec![PowerLaw {
                label: "bad guide".into(),
                exponent: nan,
                anchor: (0.0, 1.0),
                x_span: (1.0, 1.0),
            }];
            p
        }),
        ("all_nan", {
            let mut p = Plot::new("all nan", "x", "y");
            p.log_x = true;
            p.series = vec![Series::line("nan", vec![nan; 4], vec![nan; 4])];
            p
        }),
        ("log_nonpositive", {
            let mut p = Plot::new("log axes", "P", "G");
            p.log_x = true;
            p.log_y = true;
            p.series = vec![Series::markers(
                "G(P)",
                vec![-1.0, 0.0, 1e-5, 1e-4, 1e-3, 1e-2],
                vec![1.0, 1e-3, 0.0, -2.0, 3e-2, 1e-1],
            )
            .with_yerr(vec![0.5, 0.5, 0.5, 0.5, 0.05, 0.01])];
            p.vlines = vec![(0.0, "zero".into()), (1e-4, "P*".into())];
            p.hlines = vec![(-1.0, "neg".into())];
            p.bands = vec![Band {
                from: -1.0,
                to: 1e-4,
                color: Rgb::BLUE,
                label: String::new(),
            }];
            p.guides = vec![PowerLaw {
                label: "∝ P^(1/2)".into(),
                exponent: 0.5,
                anchor: (1e-3, 3e-2),
                x_span: (-1.0, 1e-2),
            }];
            p
        }),
        ("log_narrow", {
            let mut p = Plot::new("under a decade", "x", "y");
            p.log_y = true;
            p.series = vec![Series::line(
                "narrow",
                vec![1.0, 2.0, 3.0],
                vec![0.021, 0.03, 0.045],
            )];
            p
        }),
        ("bad_ranges", {
            let mut p = Plot::new("bad fixed ranges", "x", "y");
            p.x_range = Some((1.0, 1.0));
            p.y_range = Some((nan, 3.0));
            p.series = vec![Series::line("l", vec![0.0, 1.0], vec![0.0, 1.0])];
            p
        }),
        ("inset_empty", {
            let mut p = Plot::new("empty inset", "x", "y");
            p.inset = Some(Box::new(Inset {
                plot: Plot::new("", "", ""),
                corner: Corner::LowerRight,
                size: (5.0, -1.0),
            }));
            p
        }),
    ];
    for (name, plot) in &cases {
        let paths =
            write_plot(plot, &dir.path().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        let img = decode(&paths[0]);
        assert_eq!((img.width, img.height), PLOT_SIZE, "{name}");
        assert!(img.distinct() > 2, "{name}: blank image");
    }
    let mut expected: Vec<String> = cases
        .iter()
        .flat_map(|(n, _)| [format!("{n}.png"), format!("{n}.svg")])
        .collect();
    expected.sort();
    assert_eq!(
        files_in(dir.path()),
        expected,
        "temporary files left behind"
    );
}

#[test]
fn errors_name_the_file() {
    let dir = out_dir();
    let mut p = Plot::new("mismatch", "x", "y");
    p.series = vec![Series::line("short y", vec![0.0, 1.0, 2.0], vec![0.0, 1.0])];
    let err = write_plot(&p, &dir.path().join("mismatch")).unwrap_err();
    assert!(matches!(err, FigureError::Data { .. }), "{err}");
    let msg = err.to_string();
    assert!(
        msg.contains("mismatch.png") && msg.contains("short y"),
        "{msg}"
    );

    p.series = vec![Series::line("bars", vec![0.0, 1.0], vec![0.0, 1.0]).with_yerr(vec![0.1])];
    let msg = write_plot(&p, &dir.path().join("bars"))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("bars.png") && msg.contains("error bars"),
        "{msg}"
    );

    let msg = write_panels(&[], 2, &dir.path().join("none"), "t")
        .unwrap_err()
        .to_string();
    assert!(msg.contains("none.png"), "{msg}");

    // A directory that cannot be created: its would-be parent is a file.
    let blocker = dir.path().join("blocker");
    std::fs::write(&blocker, b"not a directory").unwrap();
    let ok = Plot::new("t", "x", "y");
    let err = write_plot(&ok, &blocker.join("sub").join("fig")).unwrap_err();
    assert!(matches!(err, FigureError::Io { .. }), "{err}");
    assert!(err.to_string().contains("fig.png"), "{err}");
    assert_eq!(files_in(dir.path()), ["blocker"], "nothing else written");
}

#[test]
fn writes_replace_atomically() {
    let dir = out_dir();
    let stem: PathBuf = dir.path().join("nested").join("fig.phi0.64");
    let mut plot = Plot::new("first", "x", "y");
    plot.series = vec![Series::line("a", vec![0.0, 1.0], vec![0.0, 1.0])];
    let paths = write_plot(&plot, &stem).unwrap();
    assert_eq!(paths[0].file_name().unwrap(), "fig.phi0.64.png");
    plot.title = "second".into();
    write_plot(&plot, &stem).unwrap();
    let svg = std::fs::read_to_string(&paths[1]).unwrap();
    assert!(svg.contains("second") && !svg.contains("first"));
    assert_eq!(
        files_in(&dir.path().join("nested")),
        ["fig.phi0.64.png", "fig.phi0.64.svg"]
    );
    // A directory where the figure should go is an error, not a panic; nothing is left over.
    std::fs::create_dir(dir.path().join("taken.png")).unwrap();
    let err = write_plot(&plot, &dir.path().join("taken")).unwrap_err();
    assert!(err.to_string().contains("taken.png"), "{err}");
    assert_eq!(files_in(dir.path()), ["nested", "taken.png"]);
}
