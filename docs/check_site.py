"""Check a built site offline: every internal link, image, script, stylesheet and frame resolves.

Usage: ``python docs/check_site.py [docs/_build/html]``. Each ``href`` and ``src`` of the built
pages that names no scheme is resolved against its page and must be a file of the site; a
``#fragment`` into a page must be an ``id`` of that page. The Meshcat recordings
(``replays/``) are checked as targets only: their own text is Meshcat's. Exits 1, listing
each broken reference, or 0 with the count of pages and references checked.
"""

import html.parser
import pathlib
import sys
import urllib.parse

SKIPPED_FOLDERS = ("replays", "_static", "_sources", "_images")
"""Folders whose files are targets only: recordings, theme assets, copied sources and images."""


class _References(html.parser.HTMLParser):
    """The ids of a page and the local references its elements make."""

    ATTRIBUTES = {
        "a": "href",
        "link": "href",
        "img": "src",
        "script": "src",
        "iframe": "src",
        "source": "src",
    }

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.ids, self.references = set(), []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if attrs.get("id"):
            self.ids.add(attrs["id"])
        if tag == "a" and attrs.get("name"):
            self.ids.add(attrs["name"])
        value = attrs.get(self.ATTRIBUTES.get(tag, ""))
        if value:
            self.references.append((tag, value))


def _parse(path):
    parser = _References()
    parser.feed(path.read_text(encoding="utf-8", errors="replace"))
    return parser


def local_target(value):
    """``(path, fragment)`` of a reference inside the site, or None for an external one."""
    parts = urllib.parse.urlsplit(value)
    if parts.scheme or parts.netloc or value.startswith(("mailto:", "javascript:", "data:")):
        return None
    return urllib.parse.unquote(parts.path), parts.fragment


def pages(root):
    """The site's HTML pages whose references are checked."""
    return sorted(
        path for path in root.rglob("*.html") if path.relative_to(root).parts[0] not in SKIPPED_FOLDERS
    )


def broken_references(root):
    """Each unresolved reference of the site as ``(page, reference, reason)``, and the count checked."""
    root = pathlib.Path(root).resolve()
    ids, broken, checked = {}, [], 0

    def ids_of(path):
        if path not in ids:
            ids[path] = _parse(path).ids
        return ids[path]

    for page in pages(root):
        parsed = _parse(page)
        ids[page] = parsed.ids
        for tag, value in parsed.references:
            target = local_target(value)
            if target is None:
                continue
            checked += 1
            path, fragment = target
            resolved = (page.parent / path).resolve() if path else page
            if path.endswith("/") or resolved.is_dir():
                resolved = resolved / "index.html"
            if root not in resolved.parents and resolved != root:
                broken.append((page, value, "outside the site"))
            elif not resolved.is_file():
                broken.append((page, value, "no such file"))
            elif tag in ("img", "iframe") and resolved.stat().st_size == 0:
                broken.append((page, value, "empty file"))
            elif fragment and resolved.suffix == ".html" and fragment not in ids_of(resolved):
                broken.append((page, value, f"no id {fragment!r} in {resolved.relative_to(root)}"))
    return broken, checked


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    root = pathlib.Path(argv[0] if argv else pathlib.Path(__file__).parent / "_build" / "html")
    if not (root / "index.html").is_file():
        print(f"check_site: {root} holds no built site (index.html)", file=sys.stderr)
        return 1
    broken, checked = broken_references(root)
    for page, value, reason in broken:
        print(f"{page.relative_to(root.resolve())}: {value}: {reason}", file=sys.stderr)
    count = len(pages(root.resolve()))
    print(f"check_site: {count} pages, {checked} internal references, {len(broken)} broken")
    return 1 if broken else 0


if __name__ == "__main__":
    sys.exit(main())
