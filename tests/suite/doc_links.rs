//! Every link in the README, ARCHITECTURE.md and the user guide resolves: a relative link names an
//! existing file, and a `#fragment` names a heading of that file (its slug as mdBook and GitHub
//! make it). Links inside the guide stay inside `docs/src/` (the built book has nothing else);
//! the guide names repository files as code (`scenarios/paper_example_a.json`), not as links.

use pulldown_cmark::{Event, Parser, Tag, TagEnd};
use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The anchor a heading gets: lower case, spaces to `-`, everything but letters, digits, `-` and
/// `_` dropped; a repeated one gets `-1`, `-2`, ... (mdBook's and GitHub's rule).
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

struct Page {
    links: Vec<String>,
    anchors: Vec<String>,
}

fn read_page(path: &Path) -> Page {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut links = Vec::new();
    let mut anchors = Vec::new();
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut heading: Option<String> = None;
    for event in Parser::new(&text) {
        match event {
            Event::Start(Tag::Link { dest_url, .. })
            | Event::Start(Tag::Image { dest_url, .. }) => links.push(dest_url.to_string()),
            Event::Start(Tag::Heading { id, .. }) => {
                if let Some(id) = id {
                    anchors.push(id.to_string());
                }
                heading = Some(String::new());
            }
            Event::Text(t) | Event::Code(t) => {
                if let Some(h) = heading.as_mut() {
                    h.push_str(&t);
                }
            }
            Event::End(TagEnd::Heading(_)) => {
                if let Some(h) = heading.take() {
                    let base = slug(&h);
                    let k = seen.entry(base.clone()).or_insert(0);
                    anchors.push(if *k == 0 {
                        base.clone()
                    } else {
                        format!("{base}-{k}")
                    });
                    *k += 1;
                }
            }
            Event::Html(h) | Event::InlineHtml(h) => {
                // `<a id="...">` and `<a name="...">` anchors.
                for key in ["id=\"", "name=\""] {
                    let mut rest = h.as_ref();
                    while let Some(k) = rest.find(key) {
                        rest = &rest[k + key.len()..];
                        if let Some(end) = rest.find('"') {
                            anchors.push(rest[..end].to_string());
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Page { links, anchors }
}

/// `a/b/../c` without touching the file system.
fn normalize(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

fn pages() -> Vec<PathBuf> {
    let root = Path::new(ROOT);
    let mut pages = vec![root.join("README.md"), root.join("ARCHITECTURE.md")];
    pages.extend(super::support::files_with_extension(
        &root.join("docs/src"),
        "md",
    ));
    pages
}

#[test]
fn every_link_resolves() {
    let root = Path::new(ROOT);
    let guide = root.join("docs/src");
    let mut broken = Vec::new();
    for page in pages() {
        let name = page.strip_prefix(root).unwrap().display().to_string();
        for link in read_page(&page).links {
            if link.starts_with("http://")
                || link.starts_with("https://")
                || link.starts_with("mailto:")
            {
                continue;
            }
            let (file, fragment) = match link.split_once('#') {
                Some((f, a)) => (f, Some(a)),
                None => (link.as_str(), None),
            };
            let target = if file.is_empty() {
                page.clone()
            } else {
                normalize(&page.parent().unwrap().join(file))
            };
            if page.starts_with(&guide) && !target.starts_with(&guide) {
                broken.push(format!(
                    "{name}: `{link}` leaves docs/src/ (the built book holds only docs/src/)"
                ));
                continue;
            }
            if !target.exists() {
                broken.push(format!("{name}: `{link}`: no such file"));
                continue;
            }
            if let Some(fragment) = fragment {
                if target.extension().is_some_and(|x| x == "md")
                    && !read_page(&target).anchors.iter().any(|a| a == fragment)
                {
                    broken.push(format!("{name}: `{link}`: no heading with that anchor"));
                }
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn slugs_follow_mdbook() {
    assert_eq!(slug("Exit codes and limits"), "exit-codes-and-limits");
    assert_eq!(
        slug("Running them: `cargo fuzz run <target>`"),
        "running-them-cargo-fuzz-run-target"
    );
    assert_eq!(
        slug("What the proofs found in Lemma 4.1"),
        "what-the-proofs-found-in-lemma-41"
    );
}
