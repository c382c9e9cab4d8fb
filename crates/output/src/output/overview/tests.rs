//! The overview page's HTML as text: user texts escaped, links relative, the run's numbers in
//! its tables as `summary.json` writes them, and the animation's fallbacks in order.

use super::tables::json_number;
use super::{Animation, Overview, RunSection, escape, href, render};
use crate::output::model::model_json;
use crate::output::summary::{self, Summary};
use wmr_model::scenario::Scenario;

const EVIL: &str = r#"
name = "evil.name"
description = "<script>alert('x')</script> & \"quoted\""

[robot]
kind = "differential"
wheel_radius = 0.1
half_track = 0.2

[sim]
dt = 0.1

[[segment]]
label = "<img src=x onerror=alert(1)>"
duration = 2.0
wheel_speeds = [1.0, 0.5]

[[segment]]
label = "go & stop"
duration = 20.0
goto = { x = 1.0, y = 1.0, psi_deg = 90.0, lookahead = 0.5, speed = 0.3, accel = 0.3, decel = 0.3, max_angular_speed = 1.0, goal_radius = 0.1 }
"#;

fn scenario(src: &str) -> (Scenario, Summary) {
    let sc = Scenario::parse(src, "dir/<evil>&.toml", "evil").expect("the test scenario is valid");
    let run = sc.simulation.run().expect("it runs");
    let summary = summary::build(&sc.simulation, &sc.source, &run);
    (sc, summary)
}

fn page(sc: &Scenario, summary: &Summary, animation: Animation, plots: &[String]) -> String {
    let model = model_json(&sc.simulation.robot);
    render(&Overview {
        name: &sc.simulation.name,
        source: &sc.source,
        description: sc.description.as_deref(),
        animation,
        plots,
        runs: vec![RunSection {
            name: &sc.simulation.name,
            trajectory: "trajectory.csv",
            summary,
            model: &model,
            motor_sizing: sc.sizing.as_ref(),
        }],
    })
}

fn frames() -> Animation<'static> {
    Animation {
        video: None,
        gif: Some("animation.gif"),
        first_frame: Some("frames/frame_0000.png"),
        size_px: Some([200, 100]),
        frames: Some((12, "frames")),
    }
}

#[test]
fn user_texts_are_escaped() {
    let (sc, summary) = scenario(EVIL);
    let html = page(&sc, &summary, frames(), &["plots/path.png".into()]);
    assert!(
        !html.contains("<script"),
        "no script, least of all the user's"
    );
    assert!(!html.contains("<img src=x"));
    assert!(
        html.contains("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;quoted&quot;")
    );
    assert!(html.contains("<h1>evil.name</h1>"));
    assert!(html.contains("<code>dir/&lt;evil&gt;&amp;.toml</code>"));
    assert!(html.contains("<td>&lt;img src=x onerror=alert(1)&gt;</td>"));
    assert!(html.contains("<td>go &amp; stop</td>"));
    assert!(html.contains("<caption>segment[1]: go &amp; stop</caption>"));
    // Every `<` that is not markup was escaped: each one opens a known tag.
    for (i, _) in html.match_indices('<') {
        let tag = &html[i + 1..];
        let name: String = tag
            .trim_start_matches('/')
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '!')
            .collect();
        assert!(
            [
                "!DOCTYPE",
                "html",
                "head",
                "meta",
                "title",
                "style",
                "body",
                "header",
                "h1",
                "h2",
                "h3",
                "p",
                "code",
                "a",
                "main",
                "section",
                "figure",
                "img",
                "figcaption",
                "div",
                "table",
                "thead",
                "tbody",
                "tr",
                "th",
                "td",
                "caption",
                "strong",
                "ul",
                "li",
                "footer",
                "video",
                "source",
            ]
            .contains(&name.as_str()),
            "unexpected tag <{name}"
        );
    }
}

#[test]
fn links_are_relative_and_stay_in_the_folder() {
    let (sc, summary) = scenario(EVIL);
    let animation = Animation {
        video: Some("animation.mp4"),
        ..frames()
    };
    let plots = [
        "plots/path.png".to_string(),
        "plots/a b&\"c.png".to_string(),
    ];
    let html = page(&sc, &summary, animation, &plots);
    assert!(!html.contains("http"), "nothing is fetched");
    assert!(!html.contains("//"), "no scheme-relative or absolute links");
    let mut links = 0;
    for attr in ["src=\"", "href=\"", "poster=\""] {
        for (i, _) in html.match_indices(attr) {
            let value = &html[i + attr.len()..];
            let value = &value[..value.find('"').unwrap()];
            links += 1;
            assert!(
                !value.starts_with('/') && !value.contains(':') && !value.contains(".."),
                "{attr}{value}"
            );
        }
    }
    assert!(links >= 9, "found the links: {links}");
    assert!(html.contains("<img src=\"plots/a%20b%26%22c.png\""));
    assert_eq!(href("/etc/passwd"), "%2Fetc/passwd");
    assert_eq!(href("http://x"), "http%3A//x", "no scheme survives");
    assert_eq!(escape("a<&>\"'"), "a&lt;&amp;&gt;&quot;&#39;");
    // The video comes first, with the GIF inside it for browsers that play no MP4, and the
    // first frame as its poster.
    let video = html.find("<video").unwrap();
    assert!(html[video..].starts_with("<video controls loop muted playsinline preload=\"auto\" width=\"200\" height=\"100\" poster=\"frames/frame_0000.png\">\n<source src=\"animation.mp4\" type=\"video/mp4\">\n<img src=\"animation.gif\""));
}

#[test]
fn without_a_video_the_gif_or_the_first_frame_stands_in() {
    let (sc, summary) = scenario(EVIL);
    let gif = page(&sc, &summary, frames(), &[]);
    assert!(!gif.contains("<video"));
    assert!(gif.contains("<img src=\"animation.gif\" width=\"200\" height=\"100\""));
    let still = Animation {
        gif: None,
        ..frames()
    };
    let still = page(&sc, &summary, still, &[]);
    assert!(still.contains("<img src=\"frames/frame_0000.png\""));
    assert!(!still.contains("animation.gif"));
    let none = page(&sc, &summary, Animation::default(), &[]);
    assert!(none.contains("This run drew no animation frames."));
    assert!(none.contains("This run drew no plots."));
    assert!(!none.contains("<img"));
}

#[test]
fn the_tables_hold_the_runs_numbers() {
    let (sc, summary) = scenario(EVIL);
    let html = page(&sc, &summary, frames(), &[]);
    // The final pose as summary.json has it (the title) and rounded for reading.
    let json = serde_json::to_value(&summary).unwrap();
    let fp = &json["final_pose"];
    for (key, decimals) in [("x_m", 4), ("y_m", 4), ("psi_rad", 4), ("psi_deg", 2)] {
        let exact = fp[key].to_string();
        let x = fp[key].as_f64().unwrap();
        let cell = format!(
            "<td class=\"n\" title=\"{exact}\">{}</td>",
            wmr_base::numfmt::Fixed(x, decimals)
        );
        assert!(html.contains(&cell), "final pose {key}: {cell}");
    }
    assert_eq!(
        json_number(summary.path_length_m),
        json["path_length_m"].to_string()
    );
    assert!(html.contains(&format!("title=\"{}\"", json["path_length_m"])));
    // Segment 1: wheels 1 and 0.5 rad/s on r = 0.1 m, half track 0.2 m: u = 0.075 m/s,
    // r = -0.125 rad/s, a turn radius of -0.6 m.
    let radius = &json["segments"][0]["turn_radius_m"];
    assert!((radius.as_f64().unwrap() + 0.6).abs() < 1e-12, "{radius}");
    assert!(
        html.contains(&format!("<td class=\"n\" title=\"{radius}\">-0.6000</td>")),
        "turn radius {radius}"
    );
    assert!(html.contains("<td><code>wheel_speeds</code></td>"));
    assert!(html.contains("<td class=\"n\">1.000, 0.500</td>"));
    // The model report: rank and Campion's type as `wmr model` computes them.
    assert!(html.contains("rank 2, not omnidirectional"));
    assert!(html.contains("Campion type (2, 0): <strong>differential drive</strong>"));
    assert!(html.contains("<caption>A: ω = A ζ, ζ = (u, v, r) (2 × 3)</caption>"));
    // The go-to segment's controller numbers.
    assert!(html.contains("Control statistics"));
    let seg2 = &json["segments"][1]["control"];
    let (key, value) = seg2
        .as_object()
        .unwrap()
        .iter()
        .find(|(_, v)| v.is_number())
        .unwrap();
    assert!(html.contains(&format!(
        "<tr><th scope=\"row\">{key}</th><td class=\"n\" title=\"{value}\">"
    )));
    // The same run gives the same bytes.
    assert_eq!(html, page(&sc, &summary, frames(), &[]));
}

#[test]
fn motor_sizing_shows_when_the_scenario_has_it() {
    let b = wmr_model::scenario::builtin::find("firda-two-trajectories").unwrap();
    let (sc, summary) = scenario(b.source);
    let z = sc.sizing.expect("the paper's scenario sizes its motors");
    let html = page(&sc, &summary, frames(), &[]);
    assert!(html.contains("Motor sizing"));
    assert!(html.contains(&format!("title=\"{}\"", json_number(z.power_w))));
    let (sc, summary) = scenario(EVIL);
    assert!(!page(&sc, &summary, frames(), &[]).contains("Motor sizing"));
}

#[test]
fn vector_copies_are_linked_from_their_png_not_shown_as_images() {
    let (sc, summary) = scenario(EVIL);
    let plots = [
        "plots/path.png".to_string(),
        "plots/path.svg".to_string(),
        "plots/path.pdf".to_string(),
        "plots/twist.png".to_string(),
    ];
    let html = page(&sc, &summary, frames(), &plots);
    assert_eq!(html.matches("<img src=\"plots/").count(), 2, "PNGs only");
    assert!(!html.contains("<img src=\"plots/path.svg\""));
    assert!(html.contains(
        "<figcaption>path · <a href=\"plots/path.svg\">SVG</a> · <a href=\"plots/path.pdf\">PDF</a></figcaption>"
    ));
    assert!(
        html.contains("<figcaption>twist</figcaption>"),
        "no copies, no links"
    );
}
