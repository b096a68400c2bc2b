"""Jupyter server configuration of `make explore`: the explorer saved without outputs.

`notebooks/explore.ipynb` is stored without outputs (tests/test_explore.py runs it; nbval
does not compare it). JupyterLab saves a notebook with its outputs and, on autosave, with
whatever the kernel printed; this configuration's contents manager empties the explorer's
outputs, execution counts and saved widget state before each save, so that opening and
running it through `make explore` leaves git clean. Other notebooks are saved as they are.
"""

from pathlib import Path

from jupyter_server.services.contents.largefilemanager import AsyncLargeFileManager

EXPLORER = Path(__file__).resolve().parent.parent / "notebooks" / "explore.ipynb"


def strip_explorer(model, path, contents_manager, **kwargs):
    """Empty the outputs of the explorer's notebook model before it is saved.

    Parameters
    ----------
    model : dict
        The model being saved; its "content" is the notebook when "type" is "notebook".
    path : str
        Its path, relative to the server's root folder.
    contents_manager : jupyter_server.services.contents.manager.ContentsManager
        The manager saving it (its `root_dir` locates `path`).
    """
    if model.get("type") != "notebook" or not model.get("content"):
        return
    if (Path(contents_manager.root_dir) / path).resolve() != EXPLORER:
        return
    notebook = model["content"]
    notebook["metadata"].pop("widgets", None)
    for cell in notebook["cells"]:
        if cell["cell_type"] == "code":
            cell["outputs"] = []
            cell["execution_count"] = None


class ExplorerContentsManager(AsyncLargeFileManager):
    """Jupyter server's default contents manager, with `strip_explorer` run before each
    save (besides any pre-save hook configured elsewhere)."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.register_pre_save_hook(strip_explorer)


c = get_config()  # noqa: F821 (defined by the configuration loader)
c.ServerApp.contents_manager_class = ExplorerContentsManager
