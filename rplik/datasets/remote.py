"""The catalogue of public real-robot logs that :func:`rplik.datasets.fetch` downloads.

Each :class:`RemoteDataset` names the original public repository, the commit its files are
pinned to, the licence and the citation, and one :class:`RemoteFile` per file with the path
in that repository and its SHA-256. The hashes were computed from the files as downloaded from
those commits (the shared development copy, ``../shared/realdata/<name>/``); where the
development copy holds a conversion (the Panda and KUKA CSV files), the hash is that of the
original it was made from, and the conversion is redone on this side by
:mod:`rplik.datasets.convert`.

The URL of a file is ``{base}/{owner}/{repo}/{commit}/{path}``, with ``base`` =
:data:`DEFAULT_BASE_URL` (GitHub's raw-file server) unless a mirror is named.

Examples
--------
>>> ds = REMOTE_DATASETS["franka_panda_gaz2019"]
>>> ds.licence
'GPL-3.0'
>>> ds.files[0].url("https://example.org/mirror")  # doctest: +ELLIPSIS
'https://example.org/mirror/marcocognetti/FrankaEmikaPandaDynModel/24d85ce.../exciting_traj_time.txt'
"""

from __future__ import annotations

from dataclasses import dataclass, field
from urllib.parse import quote

__all__ = ["DEFAULT_BASE_URL", "REMOTE_DATASETS", "RemoteDataset", "RemoteFile"]

#: GitHub's raw-file server: ``{base}/{owner}/{repo}/{commit}/{path}`` is one file at a commit.
DEFAULT_BASE_URL = "https://raw.githubusercontent.com"


@dataclass(frozen=True)
class RemoteFile:
    """One file of a remote dataset.

    Parameters
    ----------
    local : str
        Where it goes in the dataset's cache folder (a relative POSIX path).
    path : str
        Its path in the upstream repository at the pinned commit.
    sha256 : str
        SHA-256 of its bytes, 64 lowercase hex digits.
    repository : str
        ``owner/name`` of the GitHub repository (set by :class:`RemoteDataset`).
    commit : str
        The pinned commit, 40 hex digits (set by :class:`RemoteDataset`).
    """

    local: str
    path: str
    sha256: str
    repository: str = ""
    commit: str = ""

    def url(self, base: str = DEFAULT_BASE_URL) -> str:
        """The download URL under ``base`` (no trailing slash needed); the path is %-quoted."""
        return f"{base.rstrip('/')}/{self.repository}/{self.commit}/{quote(self.path)}"


@dataclass(frozen=True)
class RemoteDataset:
    """A public real-robot log: where it comes from, under which licence, and its files.

    Parameters
    ----------
    name : str
        The name :func:`rplik.datasets.fetch` takes.
    title : str
        One line: the robot and the recording.
    repository : str
        ``owner/name`` of the GitHub repository the files come from.
    commit : str
        The commit the files are pinned to (40 hex digits).
    licence : str
        SPDX identifier (or a short statement when the upstream states none).
    licence_note : str
        What the upstream says about the licence, in a sentence.
    citation : str
        The work to cite when using the data.
    files : tuple of RemoteFile
        The files, as downloaded.
    column_map : str
        The name of the map in :mod:`rplik.datasets.maps` (and ``rplik identify --column-map``
        choice) that reads the converted tables, or ``""`` when rplik has none.
    """

    name: str
    title: str
    repository: str
    commit: str
    licence: str
    licence_note: str
    citation: str
    files: tuple[RemoteFile, ...] = field(default_factory=tuple)
    column_map: str = ""

    def __post_init__(self) -> None:
        pinned = tuple(
            RemoteFile(f.local, f.path, f.sha256, self.repository, self.commit) for f in self.files
        )
        object.__setattr__(self, "files", pinned)

    @property
    def url(self) -> str:
        """The upstream repository at the pinned commit, for people."""
        return f"https://github.com/{self.repository}/tree/{self.commit}"


_PANDA_DIR = "matlab/data/Exciting_Traj/Trajectory_1/rbt_log"
_KUKA_DIR = "data/recorded_trajectories/2020-10-21 10s FF {0} 08ms/data.mat"

_PANDA = RemoteDataset(
    name="franka_panda_gaz2019",
    title="Franka Emika Panda, one Fourier exciting trajectory (20544 samples, 21 s, ~1 kHz)",
    repository="marcocognetti/FrankaEmikaPandaDynModel",
    commit="24d85ce4e648e2e894c832bfeee9b16711eb1a1a",
    licence="GPL-3.0",
    licence_note="the repository's LICENSE (GPL-3.0) covers the data files; no separate data "
    "licence is given",
    citation='C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, "Dynamic '
    "Identification of the Franka Emika Panda Robot With Retrieval of Feasible Parameters "
    'Using Penalty-Based Optimization", IEEE Robotics and Automation Letters 4(4), 2019',
    files=tuple(
        RemoteFile(
            f"original/exciting_traj_{part}.txt", f"{_PANDA_DIR}/exciting_traj_{part}.txt", h
        )
        for part, h in (
            ("time", "031063612f297011dc005ab29830903e36f4bfeba77bce59c0fbde13620fb20d"),
            ("positions", "50bf82a082c439aff8220e8142985c8dd783f7ddc1415987cd75c9efb88bcf69"),
            ("velocity", "3340f299e926c501b66d540fa461ea0a7184b8dda32e505ebed062db57860d49"),
            ("torques", "11fda32785bb29ce444e14e0f45f4893aab7142dc6ee29576d828ab154852f9c"),
        )
    ),
    column_map="panda",
)

_KUKA = RemoteDataset(
    name="kuka_kr300_weigand2021",
    title="KUKA KR300 R2500 ultra, trajectories A (identification), B and C (validation), "
    "6 axes, 10 s at 250 Hz each",
    repository="JonasWeigand/Robot_Identification",
    commit="9e403c07d9dadbb391a9f3921e8d219f714636a8",
    licence="MIT",
    licence_note="the repository's LICENSE (MIT)",
    citation='J. Weigand, J. Ulmen, A. Janot, M. Ruskowski, "Real-time nonlinear parameter '
    'identification for an industrial robot" (code and measurements, '
    "github.com/JonasWeigand/Robot_Identification, submitted to IROS 2021)",
    files=tuple(
        RemoteFile(f"original/rec_2020-10-21_10s_FF_{run}_08ms.mat", _KUKA_DIR.format(run), h)
        for run, h in (
            ("A", "4c152c5b7f2c899731fdeebcf0d011cc103df72be19fac160caf47aa9b73ab75"),
            ("B", "edeb35f65c4ec4bb697e757fc1e4e9668551b6fe7b2c3dbbb526d040dd8d5ce7"),
            ("C", "c5d5688521ece941e6c4afd39643a01cd36ae8c7790342640277f8b15b5515b4"),
        )
    ),
    column_map="kuka-kr300",
)

_FIGAROH = RemoteDataset(
    name="figaroh_tiago_tx40",
    title="FIGAROH examples: PAL TIAGo (torso + 7-DOF arm) joint states and mocap postures, "
    "Staubli TX40 motor-side logs, UR10 calibration poses",
    repository="thanhndv212/figaroh-examples",
    commit="c0b5c7f0fda10078be55104f9ee76ac106b7a5ee",
    licence="Apache-2.0",
    licence_note="figaroh-examples has no LICENSE file; its README says it is licensed under "
    "the same terms as the FIGAROH package, whose LICENSE is Apache-2.0",
    citation="D. V. T. Nguyen, V. Bonnet, S. Maxime, M. Gautier, P. Fernbach et al., "
    '"FIGAROH: a Python toolbox for dynamic identification and geometric calibration of '
    'robots and humans", IEEE-RAS Humanoids 2023, doi:10.1109/Humanoids57100.2023.10375232',
    files=(
        RemoteFile(
            "tiago/tiago_position.csv",
            "examples/tiago/data/identification/dynamic/tiago_position.csv",
            "4297a60d434ee89f1f424ad0da8ec65bc00072ac57eb06b94966c0819fc2786d",
        ),
        RemoteFile(
            "tiago/tiago_velocity.csv",
            "examples/tiago/data/identification/dynamic/tiago_velocity.csv",
            "269f681ca7a9511ac1698bf027ddf601e3fdb49d7d397af4810ec839f136cd69",
        ),
        RemoteFile(
            "tiago/tiago_effort.csv",
            "examples/tiago/data/identification/dynamic/tiago_effort.csv",
            "12c635987705efade603426a600f5b315add7f580c720a4b84609dadb9d0a2e9",
        ),
        RemoteFile(
            "tiago/qualysis_base_hand_calibration.csv",
            "examples/tiago/data/calibration/mocap/qualysis_base_hand_calibration.csv",
            "d7fcbd96e3e6731933a2f99b5bf65f028d90110b446d5f1a78ff74300dd2a105",
        ),
        RemoteFile(
            "staubli_tx40/pos_read_data.csv",
            "examples/staubli_TX40/data/pos_read_data.csv",
            "5cc1cecc1024ef0e331d0caba06f689456ab789ec3f1e904599c0a8be5c27bc8",
        ),
        RemoteFile(
            "staubli_tx40/curr_data.csv",
            "examples/staubli_TX40/data/curr_data.csv",
            "f4592f4ba4db42f5d7625688986be25b575ca34d0504b27979ca6b0276bd3af9",
        ),
        RemoteFile(
            "staubli_tx40/TX40_config.yaml",
            "examples/staubli_TX40/config/TX40_config.yaml",
            "0b17b5cdb953fa0d7bcfd1f2650444b53f98d414e8450d7908fcee10d65b80dc",
        ),
        RemoteFile(
            "ur10_calibration/calibration.csv",
            "examples/ur10/data/calibration.csv",
            "31d5a3d56cbb5ea3f69775a3f2620bbe31cb750e68c6a2258ed585c3f01cdfd6",
        ),
        RemoteFile(
            "ur10_calibration/ur10_config.yaml",
            "examples/ur10/config/ur10_config.yaml",
            "0443af9bd41d96212ebde757cb8194085d3a07539129ca6ac03a37486455793a",
        ),
    ),
    column_map="tiago",
)

_DAISY = RemoteDataset(
    name="daisy_robot_arm",
    title="DaISy 96-009: flexible robot arm, reaction torque -> arm acceleration, 1024 samples",
    repository="paaraujo/QNN",
    commit="94429857b0cea4ba62b98049ae3e08bf1b7edd96",
    licence="MIT (hosting repository); DaISy states none",
    licence_note="the hosting repository is MIT-licensed; the DaISy database itself (KU Leuven "
    "ESAT/SISTA) states no licence and is a public benchmark",
    citation="B. De Moor (ed.), DaISy: Database for the Identification of Systems, KU Leuven "
    "ESAT/SISTA, data set 96-009 (flexible robot arm, contributed by W. Favoreel)",
    files=(
        RemoteFile(
            "robot_arm.dat",
            "data/robot_arm.dat",
            "7577818296239b7a47d1db59abac7ae03fe106f246e0a001152fcc0a733d83c7",
        ),
    ),
)

#: Every dataset :func:`rplik.datasets.fetch` knows, by name.
REMOTE_DATASETS: dict[str, RemoteDataset] = {d.name: d for d in (_PANDA, _KUKA, _FIGAROH, _DAISY)}
