"""The comparison report: renders the stages' artifacts (figures, tables, the HTML and
Markdown pages) and checks the page in a browser; it computes nothing a stage computes."""
