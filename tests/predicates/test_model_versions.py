"""Model versions: the shipped files archived as v1, candidates that load nowhere, promotion and rollback."""

import hashlib
import io
import shutil

import pytest
import torch

from domain.errors import UnknownNameError
from predicates.contact.contact_net import NAME, ContactNet, load_contact_net
from predicates.model_card import WEIGHTS_DIR, ModelCard
from predicates.model_versions import Decision, ModelVersions


def digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture()
def weights(tmp_path):
    card = ModelCard.read(NAME)
    for name in (f"{NAME}.json", card.weights_file):
        shutil.copyfile(WEIGHTS_DIR / name, tmp_path / name)
    return tmp_path


def other_weights(seed: int) -> bytes:
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        model = ContactNet()
    buffer = io.BytesIO()
    torch.save(model.state_dict(), buffer)
    return buffer.getvalue()


def candidate(versions: ModelVersions, seed: int, accepted: bool | None = True):
    weights = other_weights(seed)
    card = versions.current_card().model_copy(update={"version": f"9-{seed}"})
    version = versions.add(card, weights, versions.sync().promoted)
    if accepted is not None:
        versions.judge(version.label, accepted, "test")
    return version


def test_the_shipped_files_are_archived_as_v1_and_stay_what_loads(weights):
    before = digest(weights / f"{NAME}.pt")
    catalogue = ModelVersions(NAME, weights).sync()
    assert catalogue.promoted == "v1" and catalogue.versions[0].decision is Decision.SHIPPED
    archived = weights / "versions" / NAME / "v1" / f"{NAME}.pt"
    assert digest(archived) == before == digest(weights / f"{NAME}.pt")
    assert load_contact_net(weights).version == ModelCard.read(NAME).version
    assert ModelVersions(NAME, weights).sync() == catalogue  # idempotent


def test_a_candidate_loads_nowhere_until_promoted_and_only_if_accepted(weights):
    versions = ModelVersions(NAME, weights)
    refused = candidate(versions, 1, accepted=False)
    assert refused.label == "v2" and versions.current_label() == "v1"
    with pytest.raises(UnknownNameError, match="accepted version"):
        versions.promote(refused.label, "no")
    accepted = candidate(versions, 2)
    versions.promote(accepted.label, "gate passed")
    assert versions.current_label() == "v3"
    assert load_contact_net(weights).version == "9-2"
    assert load_contact_net(versions.directory("v1")).version == ModelCard.read(NAME).version


def test_rollback_restores_the_previous_version_and_refuses_refused_ones(weights):
    versions = ModelVersions(NAME, weights)
    shipped = digest(weights / f"{NAME}.pt")
    candidate(versions, 1, accepted=False)
    versions.promote(candidate(versions, 2).label, "gate passed")
    versions.promote(candidate(versions, 3).label, "gate passed")
    assert versions.rollback().version == "v3"
    assert versions.rollback().version == "v1"
    assert digest(weights / f"{NAME}.pt") == shipped and versions.current_label() == "v1"
    with pytest.raises(UnknownNameError, match="promoted before v1"):
        versions.rollback()
    with pytest.raises(UnknownNameError, match="earlier promoted version"):
        versions.rollback("v2")  # refused by the gate: never loads
    assert versions.rollback("v4").version == "v4"


def test_files_written_outside_the_catalogue_are_archived_not_lost(weights):
    versions = ModelVersions(NAME, weights)
    versions.sync()
    (weights / f"{NAME}.pt").write_bytes(other_weights(7))  # what `unfasten train contact-state` does
    catalogue = versions.sync()
    assert catalogue.promoted == "v2" and catalogue.versions[-1].decision is Decision.OUTSIDE
    assert versions.rollback().version == "v1"
    assert digest(weights / f"{NAME}.pt") == digest(WEIGHTS_DIR / f"{NAME}.pt")


def test_a_card_without_run_data_writes_as_before(tmp_path):
    ModelCard.read(NAME).write(tmp_path)
    assert (tmp_path / f"{NAME}.json").read_text() == (WEIGHTS_DIR / f"{NAME}.json").read_text()
