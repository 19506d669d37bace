"""Build an ORB vocabulary (DBoW2 text format) from frames, so ORB-SLAM3 runs on a fresh machine.

ORB-SLAM3 needs a bag-of-words vocabulary for relocalisation and loop detection. The usual
``ORBvoc.txt`` is a 139 MB download; sk8o never downloads one. Instead this module clusters ORB
descriptors of recorded or simulated frames into a k-ary tree (hierarchical k-majority, the
binary-descriptor form of k-means that DBoW2 uses) and writes it in the text format
``ORB_SLAM3::ORBVocabulary::loadFromTextFile`` reads: a header ``k L scoring weighting`` and one
line per node ``parent is_leaf d0 .. d31 weight``, leaf weights being the IDF over the frames.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import cv2
import numpy as np

from perception.slam.features import hamming

SCORING_L1 = 0
WEIGHTING_TF_IDF = 0


class VocabularyError(ValueError):
    """Too little data to build a vocabulary, or parameters DBoW2 refuses."""


@dataclass
class Vocabulary:
    k: int
    levels: int
    parent: np.ndarray  # (n_nodes,) parent of node i+1 (the root, node 0, is implicit)
    is_leaf: np.ndarray  # (n_nodes,) bool
    descriptors: np.ndarray  # (n_nodes, 32) uint8
    weights: np.ndarray  # (n_nodes,) float, IDF for leaves and 0 for inner nodes

    @property
    def n_words(self) -> int:
        return int(self.is_leaf.sum())


def collect_descriptors(colour_frames: Iterable[np.ndarray], n_features: int = 2000,
                        scale_factor: float = 1.2, n_levels: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """ORB descriptors of RGB frames with the index of the frame each came from."""
    orb = cv2.ORB.create(nfeatures=n_features, scaleFactor=scale_factor, nlevels=n_levels)
    descriptors = []
    owners = []
    for index, colour in enumerate(colour_frames):
        grey = cv2.cvtColor(colour, cv2.COLOR_RGB2GRAY) if colour.ndim == 3 else colour
        _, d = orb.detectAndCompute(grey, None)
        if d is not None:
            descriptors.append(d)
            owners.append(np.full(d.shape[0], index, dtype=np.int64))
    if not descriptors:
        raise VocabularyError("no ORB features in the given frames; are they all black?")
    return np.vstack(descriptors), np.concatenate(owners)


def _k_majority(desc: np.ndarray, k: int, rng: np.random.Generator, iterations: int) -> np.ndarray:
    """Cluster labels of binary descriptors: k-means++ seeding, Hamming assignment, bit majority."""
    n = desc.shape[0]
    centres = [desc[rng.integers(n)]]
    d_min = hamming(desc, centres[0][None, :]).astype(np.float64)
    for _ in range(1, k):
        p = d_min ** 2
        total = p.sum()
        choice = rng.integers(n) if total == 0 else rng.choice(n, p=p / total)
        centres.append(desc[choice])
        d_min = np.minimum(d_min, hamming(desc, desc[choice][None, :]))
    centres_arr = np.array(centres)
    labels = np.zeros(n, dtype=np.int64)
    bits = np.unpackbits(desc, axis=1).astype(np.float32)
    for it in range(iterations):
        dist = hamming(desc[:, None, :], centres_arr[None, :, :])
        new_labels = np.argmin(dist, axis=1)
        if it > 0 and np.array_equal(new_labels, labels):
            break
        labels = new_labels
        counts = np.bincount(labels, minlength=k)
        one_hot = np.zeros((k, n), dtype=np.float32)
        one_hot[labels, np.arange(n)] = 1.0
        sums = one_hot @ bits
        filled = counts > 0
        majority = (2 * sums[filled] >= counts[filled, None]).astype(np.uint8)
        centres_arr[filled] = np.packbits(majority, axis=1)
    return labels


def build_vocabulary(descriptors: np.ndarray, owners: np.ndarray, k: int = 10, levels: int = 4,
                     seed: int = 0, iterations: int = 10) -> Vocabulary:
    """Hierarchical k-majority tree over ``descriptors``; ``owners`` gives each one's frame."""
    if not (2 <= k <= 20 and 1 <= levels <= 10):
        raise VocabularyError(f"DBoW2 accepts 2 <= k <= 20 and 1 <= levels <= 10, got k={k}, levels={levels}")
    if descriptors.shape[0] < k:
        raise VocabularyError(f"need at least k={k} descriptors, got {descriptors.shape[0]}")
    rng = np.random.default_rng(seed)
    parent: list[int] = []
    is_leaf: list[bool] = []
    node_desc: list[np.ndarray] = []
    leaf_members: dict[int, np.ndarray] = {}
    queue: list[tuple[int, np.ndarray, int]] = [(0, np.arange(descriptors.shape[0]), 0)]
    while queue:
        node, members, level = queue.pop(0)
        subset = descriptors[members]
        if members.shape[0] <= k:
            groups = [np.array([m]) for m in members]
        else:
            labels = _k_majority(subset, k, rng, iterations)
            groups = [members[labels == c] for c in range(k) if np.any(labels == c)]
        for group in groups:
            bits = np.unpackbits(descriptors[group], axis=1)
            centre = np.packbits((2 * bits.sum(axis=0) >= group.shape[0]).astype(np.uint8))
            child = len(parent) + 1
            parent.append(node)
            node_desc.append(centre)
            leaf = level + 1 >= levels or group.shape[0] <= 1
            is_leaf.append(leaf)
            if leaf:
                leaf_members[child] = group
            else:
                queue.append((child, group, level + 1))
    n_frames = int(np.unique(owners).shape[0])
    weights = np.zeros(len(parent))
    for child, group in leaf_members.items():
        n_i = int(np.unique(owners[group]).shape[0])
        weights[child - 1] = math.log(n_frames / n_i) if n_i > 0 else 0.0
    return Vocabulary(k, levels, np.array(parent), np.array(is_leaf), np.array(node_desc, dtype=np.uint8),
                      weights)


def write_dbow2_text(vocabulary: Vocabulary, path: str | Path) -> Path:
    """Write the vocabulary as ORB-SLAM's ``ORBvoc.txt`` text format (no trailing newline)."""
    lines = [f"{vocabulary.k} {vocabulary.levels} {SCORING_L1} {WEIGHTING_TF_IDF}"]
    for p, leaf, d, w in zip(vocabulary.parent, vocabulary.is_leaf, vocabulary.descriptors,
                             vocabulary.weights, strict=True):
        lines.append(f"{int(p)} {int(leaf)} " + " ".join(str(int(b)) for b in d) + f" {w:.6f}")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    # DBoW2 reads node lines until EOF; a final newline would add an empty node.
    out.write_text("\n".join(lines))
    return out


def read_dbow2_header(path: str | Path) -> tuple[int, int, int]:
    """(k, levels, number of nodes) of a DBoW2 text vocabulary, to check a file before loading it."""
    with open(path) as f:
        header = f.readline().split()
        n_nodes = sum(1 for line in f if line.strip())
    if len(header) != 4:
        raise VocabularyError(f"{path}: first line must be 'k L scoring weighting', got {' '.join(header)!r}")
    return int(header[0]), int(header[1]), n_nodes
