//! report.html in a real browser: headless Chromium loads the page from disk with every host
//! unresolvable, and a checker script (added to a copy of the page, not to the page itself)
//! records script errors, failed resource loads and broken images into the DOM; Chromium's
//! console log goes to stderr. A planted page shows that both catch what they should.
//!
//! Without Chromium the tests skip with a message; with `CI` set they fail.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("glint-html-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The Chromium binary, or `None` (skip) when it is not installed and `CI` is unset.
fn chromium() -> Option<PathBuf> {
    let found = ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .find_map(|name| {
            std::env::var_os("PATH").and_then(|p| {
                std::env::split_paths(&p)
                    .map(|d| d.join(name))
                    .find(|f| f.is_file())
            })
        });
    if found.is_none() {
        assert!(
            std::env::var_os("CI").is_none(),
            "chromium is not installed (apt-get install chromium); CI is set, so this fails"
        );
        eprintln!("skipped: chromium is not installed (apt-get install chromium)");
    }
    found
}

/// Records script errors (uncaught, or `console.error`), failed loads and broken images, then
/// writes them as JSON into `<pre id="glint-check">` once the page has loaded.
const CHECKER: &str = r#"<script>(function(){var p=[];
window.addEventListener("error",function(e){var t=e.target;p.push(t&&t.tagName?"failed load: "+t.tagName+" "+(t.src||t.href):"script error: "+e.message);},true);
var ce=console.error;console.error=function(){p.push("console.error: "+Array.prototype.join.call(arguments," "));ce.apply(console,arguments);};
window.addEventListener("load",function(){document.querySelectorAll("img").forEach(function(i){if(!i.complete||i.naturalWidth===0)p.push("broken image: "+i.src);});
var r=document.createElement("pre");r.id="glint-check";r.textContent=JSON.stringify(p);document.body.appendChild(r);});})();</script>"#;

/// Load `page` (a copy with the checker) in headless Chromium: (the rendered DOM, the problems
/// found: the checker's list and every console message Chromium logged).
fn load(chrome: &Path, page: &Path) -> (String, Vec<String>) {
    let html = std::fs::read_to_string(page).unwrap();
    let i = html.find("<head>").expect("a <head>") + "<head>".len();
    let dir = page.parent().unwrap();
    let checked = dir.join("checked.html");
    std::fs::write(&checked, format!("{}{CHECKER}{}", &html[..i], &html[i..])).unwrap();
    let profile = dir.join("chromium-profile");
    let url = format!("file://{}", checked.canonicalize().unwrap().display());
    let mut child = Command::new(chrome)
        .args([
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
            "--host-resolver-rules=MAP * ~NOTFOUND",
            "--virtual-time-budget=5000",
            "--dump-dom",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(&url)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    // read both pipes while it runs; give up (kill) after two minutes
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut out, &mut s).unwrap();
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut err, &mut s).unwrap();
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(120) {
            child.kill().unwrap();
            panic!("chromium did not finish {url} within 120 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let (dom, stderr) = (t_out.join().unwrap(), t_err.join().unwrap());
    assert!(status.success(), "chromium failed on {url}: {stderr}");
    let mut problems: Vec<String> = stderr
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(|l| format!("console: {l}"))
        .collect();
    let start_tag = "<pre id=\"glint-check\">";
    match dom.find(start_tag) {
        Some(a) => {
            let rest = &dom[a + start_tag.len()..];
            let json = &rest[..rest.find("</pre>").expect("</pre>")];
            let json = json
                .replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&amp;", "&");
            let list: Vec<String> = serde_json::from_str(&json).unwrap();
            problems.extend(list);
        }
        None => problems.push("the checker did not report (the page did not load)".into()),
    }
    (dom, problems)
}

#[test]
fn a_planted_script_error_and_a_broken_image_are_caught() {
    let Some(chrome) = chromium() else { return };
    let d = tmp("planted");
    let clean = d.join("clean/page.html");
    std::fs::create_dir_all(clean.parent().unwrap()).unwrap();
    std::fs::write(
        &clean,
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>t</title></head><body><p>ok</p></body></html>",
    )
    .unwrap();
    let (_, p) = load(&chrome, &clean);
    assert!(p.is_empty(), "a clean page has no problems: {p:?}");

    let bad = d.join("bad/page.html");
    std::fs::create_dir_all(bad.parent().unwrap()).unwrap();
    std::fs::write(
        &bad,
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>t</title></head><body>\
         <img src=\"missing.png\"><img src=\"https://example.com/x.png\">\
         <script>console.error(\"planted message\"); notDefined();</script></body></html>",
    )
    .unwrap();
    let (_, p) = load(&chrome, &bad);
    let has = |s: &str| p.iter().any(|x| x.contains(s));
    assert!(
        has("script error: Uncaught ReferenceError: notDefined"),
        "{p:?}"
    );
    assert!(has("console.error: planted message"), "{p:?}");
    assert!(has("console: ") && has("planted message"), "{p:?}");
    assert!(has("broken image: file://"), "{p:?}");
    assert!(has("broken image: https://example.com/x.png"), "{p:?}");
}

/// The cells of every `<tr>` of every table in `html`: each row as long as its header.
fn check_tables(html: &str) {
    for (k, table) in html.split("<table>").skip(1).enumerate() {
        let table = &table[..table.find("</table>").expect("</table>")];
        let rows: Vec<usize> = table
            .split("<tr>")
            .skip(1)
            .map(|r| r.matches("<td>").count() + r.matches("<th>").count())
            .collect();
        assert!(
            rows.iter().all(|&n| n == rows[0]),
            "table {k}: rows of {rows:?} cells"
        );
    }
}

#[test]
fn report_html_is_self_contained_and_renders_every_plot_cleanly() {
    let Some(chrome) = chromium() else { return };
    let d = tmp("report");
    let out = d.join("r");
    let o = Command::new(env!("CARGO_BIN_EXE_glint"))
        .args([
            "report",
            "--config",
            "q8",
            "--config",
            "q10-half-even",
            "--n",
            "16..=64",
            "--no-hw",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = out.join("report.html");
    let html = std::fs::read_to_string(&page).unwrap();
    // nothing from anywhere else: no script, style sheet, font, image or frame; the only URL
    // is the SVG namespace
    for bad in [
        "<script",
        "<link",
        "<img",
        "<iframe",
        "@import",
        "url(",
        "@font-face",
    ] {
        assert!(!html.contains(bad), "report.html contains {bad}");
    }
    assert_eq!(
        html.matches("http").count(),
        html.matches("xmlns=\"http://www.w3.org/2000/svg\"").count(),
        "a URL other than the SVG namespace"
    );
    check_tables(&html);
    // the tables of report.md and the paper reproduction are on the page
    for s in [
        "eff. bits vs cs_16",
        "<h2>Recommendation</h2>",
        "Energy: paper, exact and safe coefficients",
        "Reproduction of the paper",
        "minimax of |res(n)|",
        "q10-half-even",
        // the error plot's caption says why its x range starts where it does
        "to 1 because below that both the lobe",
    ] {
        assert!(html.contains(s), "report.html lacks {s}");
    }

    let (dom, problems) = load(&chrome, &page);
    assert!(problems.is_empty(), "{problems:?}");
    let mut plots = 0;
    for e in std::fs::read_dir(&out).unwrap() {
        let name = e.unwrap().file_name().into_string().unwrap();
        if let Some(stem) = name.strip_suffix(".svg") {
            let tag = format!("<figure id=\"plot-{stem}\">");
            let at = dom
                .find(&tag)
                .unwrap_or_else(|| panic!("{name} is not in the rendered page"));
            let fig = &dom[at..at + dom[at..].find("</figure>").unwrap()];
            assert!(fig.contains("<svg") && fig.contains("</svg>"), "{name}");
            // the same drawing as the file (its title)
            let svg = std::fs::read_to_string(out.join(&name)).unwrap();
            let title = svg.split("font-size=\"15\">").nth(1).unwrap();
            let title = &title[..title.find('<').unwrap()];
            assert!(fig.contains(title), "{name}: {title}");
            plots += 1;
        }
    }
    assert!(plots >= 3, "{plots} plots");
}
