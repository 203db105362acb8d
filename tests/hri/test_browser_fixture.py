"""The headless browser the report and teaching-page tests rely on starts and renders a page."""


def test_browser_renders_and_measures_an_element(browser):
    browser.get("data:text/html,<div id='box' style='width:321px;height:123px'>x</div>")
    box = browser.find_element("id", "box")
    assert (box.size["width"], box.size["height"]) == (321, 123)
    assert len(browser.get_screenshot_as_png()) > 1000
