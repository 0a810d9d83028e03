# Jupyter Book 1 configuration of the static course site (make site). The book's source is the
# repository root (make site passes it), so the notebooks are published from notebooks/ as they
# are committed: executed, with the outputs nbval checks. Nothing is re-executed.
title: "Flexible-arm vibration control: SMC and SMCDE"
author: "The flexarm toolbox course"
copyright: "2026"
only_build_toc_files: true
exclude_patterns: [".venv*", "out", "book/node_modules", "tests", "benchmarks", "app", "**.ipynb_checkpoints"]

execute:
  execute_notebooks: "off"

parse:
  myst_enable_extensions: [dollarmath, amsmath, html_image, html_admonition, substitution]
  myst_substitutions:
    # the landing page's launch links (book/index.md); tools/publish.py writes them for a REPO_URL
    launch: "A copy of this site built with `make site REPO_URL=...` has launch buttons on every notebook page."
    # the table of decks and handouts (tools/publish.py writes it from the notebooks)
    decks: ""

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  use_download_button: false
  home_page_in_navbar: true
  # both licences on every page (LICENSE, LICENSE-content)
  extra_footer: >-
    <p>Course text and figures: <a href="https://creativecommons.org/licenses/by/4.0/">CC BY 4.0</a>;
    code (flexarm_lib, tools, the notebooks' code cells):
    <a href="https://opensource.org/license/bsd-3-clause">BSD-3-Clause</a>.
    Cite as in the repository's CITATION.cff.</p>

# make site REPO_URL=https://github.com/OWNER/REPO [HUB_URL=https://hub.example.edu]
# [BINDER_URL=...] [REPO_BRANCH=main] fills these in (tools/publish.py): a Binder and a JupyterHub
# (nbgitpuller) launch button on every notebook page. Without REPO_URL there are none.
launch_buttons:
  notebook_interface: "jupyterlab"
  binderhub_url: ""
  jupyterhub_url: ""
  thebe: false

sphinx:
  # merge sphinx.config into the settings Jupyter Book derives (html_theme_options below would
  # otherwise replace the launch buttons, the repository and the footer: no launch button)
  recursive_update: true
  # the figures' alt text, from book/alt_text.yml (tools/alt_text.py); the notebooks are untouched
  local_extensions:
    alt_text: ../tools
  config:
    # every asset comes from the site's own folder: MathJax 3 from npm (book/package-lock.json)
    mathjax_path: "../mathjax/tex-chtml.js"     # relative to _static/: the copy at the site root
    html_extra_path: ["out/site-assets"]
    # no widget renderer from a CDN: explorer cells show their still PNG and a line
    nb_ipywidgets_js: {}
    nb_mime_priority_overrides:
      - ["html", "application/vnd.jupyter.widget-view+json", null]
    # merged into the theme options derived from launch_buttons, repository and html (above)
    html_theme_options:
      navigation_with_keys: false
    suppress_warnings: ["myst.header", "mystnb.unknown_mime_type"]
