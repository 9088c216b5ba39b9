//! The replay page: `assets/replay.html` with the style, the renderer and the run's data put
//! in its placeholders, so that the one file needs nothing else (no network, no server).

use skyarm_spec::Model;

use crate::Recording;

const TEMPLATE: &str = include_str!("../assets/replay.html");
const STYLE: &str = include_str!("../assets/replay.css");
const SCRIPT: &str = include_str!("../assets/viewer.js");

/// The page replaying `rec` on `model` (which must be the run's: [`Recording::check_model`]).
pub fn html(model: &Model, rec: &Recording) -> Result<String, String> {
    rec.check_model(model)?;
    let data = crate::scene::json(model, rec)?;
    Ok(fill(&rec.record.label, &data))
}

/// The template with its placeholders filled. JSON inside `<script>` ends the element at
/// the first `</`; `<\/` is the same JSON string.
fn fill(title: &str, data: &str) -> String {
    let escaped = title.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
    TEMPLATE.replace("@@TITLE@@", &escaped).replacen("@@STYLE@@", STYLE, 1).replacen("@@DATA@@", &data.replace("</", "<\\/"), 1).replacen(
        "@@SCRIPT@@",
        SCRIPT,
        1,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each placeholder is in the template as often as filled, and none is left after filling (the style,
    /// the script and the data have none of their own).
    #[test]
    fn every_placeholder_is_filled_once() {
        // The title twice (the tab's and the heading), the rest once.
        for (p, count) in [("@@TITLE@@", 2), ("@@STYLE@@", 1), ("@@DATA@@", 1), ("@@SCRIPT@@", 1)] {
            assert_eq!(TEMPLATE.matches(p).count(), count, "{p}");
            assert!(!STYLE.contains(p) && !SCRIPT.contains(p), "{p}");
        }
        let page = fill("a <b> & c", "{\"label\":\"</script>\"}");
        assert!(!page.contains("@@"), "a placeholder is left");
        assert!(page.contains("a &lt;b&gt; &amp; c"));
        assert!(page.contains("{\"label\":\"<\\/script>\"}"));
        assert_eq!(page.matches("</script>").count(), TEMPLATE.matches("</script>").count());
    }

    /// The page loads nothing: no `src=` or `href=` to another file, no fetch.
    #[test]
    fn nothing_comes_from_the_network() {
        for text in [TEMPLATE, SCRIPT, STYLE] {
            for needle in ["src=", "href=", "http://", "https://", "fetch(", "XMLHttpRequest", "import("] {
                assert!(!text.contains(needle), "`{needle}` in an asset");
            }
        }
    }
}
